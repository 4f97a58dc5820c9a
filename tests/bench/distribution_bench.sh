#!/usr/bin/env bash
# Distribution efficiency: the same sweep run by the master with 1 local
# worker and with 2, and by a single in-process loop over exactly the
# evaluations the 1-worker run stored; all in one run, side by side.
#
#   tests/bench/distribution_bench.sh [--rounds N] [--prefetch P] [SWEEP.toml] [OUT_DIR]
#
# --rounds N (default 1) repeats the three runs N times, rotating their order
# each round so that a drifting machine does not favour one of them, keeps
# each round in OUT_DIR/round-K and ends with the median of each ratio.
# --prefetch P (default 1, the master's default) queues P jobs per worker
# behind its running one (ercs-master --worker-prefetch).
#
# SWEEP defaults to tests/bench/distribution.toml (a few minutes in all on 2
# cores); OUT_DIR (default: a new /tmp/ercs-bench-dist.XXXXXX) keeps the
# databases, master logs and one JSON per run (sweep_probe.py). ERCS_BIN_DIR
# picks the binaries (default: build/bin of this tree).
#
# Evaluations per second of a sweep run = evaluations / master lifetime
# (spawn to exit), so worker spawn and connect, the last generation's tail
# and shutdown are all part of the sweep's cost. The in-process loop is timed
# from its first evaluation to its last (reading the ledger is not timed).
# Targets: 1 worker >= 97% of the in-process loop; 2 workers >= 1.9x 1 worker.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
ROUNDS=1
PREFETCH=1
while [ $# -gt 0 ]; do
  case $1 in
    --rounds)
      ROUNDS=${2:?--rounds needs a number}
      [[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || { echo "--rounds: '$ROUNDS' is not a positive integer" >&2; exit 2; }
      shift 2 ;;
    --prefetch)
      PREFETCH=${2:?--prefetch needs a number}
      [[ "$PREFETCH" =~ ^[0-9]+$ ]] || { echo "--prefetch: '$PREFETCH' is not a non-negative integer" >&2; exit 2; }
      shift 2 ;;
    *) break ;;
  esac
done
SWEEP=${1:-$HERE/distribution.toml}
OUT=${2:-$(mktemp -d /tmp/ercs-bench-dist.XXXXXX)}
mkdir -p "$OUT"
for b in ercs-master ercs-worker ercs-bench-inprocess; do
  [ -x "$BIN/$b" ] || { echo "missing $BIN/$b (build it: ninja -C build $b)" >&2; exit 2; }
done
probe() { python3 "$HERE/sweep_probe.py" run --bin "$BIN" --sweep "$SWEEP" --prefetch "$PREFETCH" "$@" >/dev/null; }

echo "distribution benchmark: $SWEEP -> $OUT, $ROUNDS round(s), prefetch $PREFETCH (load average $(cut -d' ' -f1-3 /proc/loadavg))"
run_w1() {
  probe --db "$R/w1.db" --workers 1 --log "$R/w1.log" --out "$R/w1.json"
  echo "  1 worker done: $(python3 -c "import json; r=json.load(open('$R/w1.json')); print(f\"{r['evaluations']} evaluations in {r['wall_s']:.1f} s\")")"
}
run_w2() {
  probe --db "$R/w2.db" --workers 2 --log "$R/w2.log" --out "$R/w2.json"
  echo "  2 workers done"
}
run_a() {
  # the loop replays the 1-worker run's ledger; in a round that runs the
  # loop first, that is the previous round's (the same sweep)
  local db=$R/w1.db
  [ -f "$db" ] || db=${PREV:+$PREV/w1.db}
  if [ -z "$db" ] || [ ! -f "$db" ]; then run_w1; db=$R/w1.db; DONE_W1=1; fi
  echo "$(cut -d' ' -f1 /proc/loadavg)" >"$R/load_a"
  "$BIN/ercs-bench-inprocess" --db "$db" --json >"$R/inprocess.json"
  echo "  in-process loop done (fitnesses reproduced bit for bit)"
}
PREV=
for ((k = 1; k <= ROUNDS; ++k)); do
  R=$OUT/round-$k
  [ "$ROUNDS" -eq 1 ] && R=$OUT
  mkdir -p "$R"
  rm -f "$R"/w1.db* "$R"/w2.db*
  DONE_W1=0
  case $(( (k - 1) % 3 )) in
    0) order="w1 w2 a" ;;
    1) order="w2 a w1" ;;
    *) order="a w1 w2" ;;
  esac
  echo "round $k: $order"
  for step in $order; do
    if [ "$step" = w1 ] && [ "$DONE_W1" = 1 ]; then continue; fi
    "run_$step"
  done
  PREV=$R
  python3 - "$R" "$(cat "$R/load_a")" <<'EOF'
import json, sys
out, load_a = sys.argv[1], float(sys.argv[2])
w1 = json.load(open(f"{out}/w1.json")); w2 = json.load(open(f"{out}/w2.json"))
a = json.load(open(f"{out}/inprocess.json"))
if w1["evaluations"] != w2["evaluations"]:
    print(f"WARNING: 1-worker run stored {w1['evaluations']} evaluations, 2-worker run {w2['evaluations']}")
rows = [
    ("(a) in-process loop", a["evaluations"], a["loop_s"], a["evals_per_s"], None, None, load_a),
    ("(b) master + 1 worker", w1["evaluations"], w1["wall_s"], w1["evals_per_s"], w1["idle_share"],
     w1["startup_s"], w1["loadavg_start"]),
    ("(b) master + 2 workers", w2["evaluations"], w2["wall_s"], w2["evals_per_s"], w2["idle_share"],
     w2["startup_s"], w2["loadavg_start"]),
]
print(f"\n{'run':<24}{'evaluations':>12}{'wall s':>9}{'evals/s':>9}{'idle':>8}{'startup s':>11}{'load':>7}")
for name, n, wall, rate, idle, start, load in rows:
    idle_s = f"{idle:8.1%}" if idle is not None else f"{'-':>8}"
    start_s = f"{start:11.2f}" if start is not None else f"{'-':>11}"
    print(f"{name:<24}{n:>12}{wall:>9.1f}{rate:>9.2f}{idle_s}{start_s}{load:>7.2f}")
eff = w1["evals_per_s"] / a["evals_per_s"]
scale = w2["evals_per_s"] / w1["evals_per_s"]
print(f"\n1 worker / in-process:  {eff:6.3f}   (target >= 0.97: {'met' if eff >= 0.97 else 'MISSED'})")
print(f"2 workers / 1 worker:   {scale:6.3f}   (target >= 1.90: {'met' if scale >= 1.9 else 'MISSED'})")
# CPU per evaluation does not depend on what else the machine runs: on a
# shared machine it is the steadier view of the distribution's overhead
cpu_a = a["loop_cpu_s"] / a["evaluations"]
print(f"CPU s per evaluation:   in-process {cpu_a:.4f}, 1 worker {w1['cpu_s_per_eval']:.4f} "
      f"({cpu_a / w1['cpu_s_per_eval']:.3f} of it), 2 workers {w2['cpu_s_per_eval']:.4f} "
      f"({cpu_a / w2['cpu_s_per_eval']:.3f}); master CPU {w1['master_cpu_s']:.2f} s / {w2['master_cpu_s']:.2f} s")
print(f"mean Evaluate() wall time: in-process {a['mean_eval_s']:.4f} s, 1 worker {w1['mean_eval_s']:.4f} s, "
      f"2 workers {w2['mean_eval_s']:.4f} s")
# The same evaluations take 10-25% more or less time from one minute to the
# next on a shared VM. Each run's evaluations/s times its own mean
# Evaluate() time is its busy share, which the machine's speed does not
# move: the ratios at equal Evaluate() speed. (For 2 workers it leaves out
# what CPU contention adds inside Evaluate(); the raw ratio keeps it.)
busy_a = a["evals_per_s"] * a["mean_eval_s"]
busy_1 = w1["evals_per_s"] * w1["mean_eval_s"]
busy_2 = w2["evals_per_s"] * w2["mean_eval_s"]
eff_eq, scale_eq = busy_1 / busy_a, busy_2 / busy_1
print(f"at equal Evaluate() speed: 1 worker / in-process {eff_eq:.3f}, 2 workers / 1 worker {scale_eq:.3f}")
summary = {"inprocess_evals_per_s": a["evals_per_s"], "w1_evals_per_s": w1["evals_per_s"],
           "w2_evals_per_s": w2["evals_per_s"], "w1_over_inprocess": eff, "w2_over_w1": scale,
           "w1_over_inprocess_equal_speed": eff_eq, "w2_over_w1_equal_speed": scale_eq,
           "w1_idle_share": w1["idle_share"], "w2_idle_share": w2["idle_share"],
           "inprocess_cpu_s_per_eval": cpu_a, "w1_cpu_s_per_eval": w1["cpu_s_per_eval"],
           "w2_cpu_s_per_eval": w2["cpu_s_per_eval"]}
json.dump(summary, open(f"{out}/summary.json", "w"), indent=1)
EOF
  echo "details: $R/{w1,w2,inprocess,summary}.json"
done

if [ "$ROUNDS" -gt 1 ]; then
  python3 - "$OUT" "$ROUNDS" <<'EOF'
import json, statistics, sys
out, n = sys.argv[1], int(sys.argv[2])
rs = [json.load(open(f"{out}/round-{k}/summary.json")) for k in range(1, n + 1)]
def med(key): return statistics.median(r[key] for r in rs)
print(f"\nover {n} rounds (median; each round's value):")
for key, target in (("w1_over_inprocess", 0.97), ("w2_over_w1", 1.9),
                    ("w1_over_inprocess_equal_speed", 0.97), ("w2_over_w1_equal_speed", 1.9)):
    m = med(key)
    print(f"  {key:<30} {m:6.3f}  ({' '.join(f'{r[key]:.3f}' for r in rs)})  target >= {target}: {'met' if m >= target else 'MISSED'}")
for key in ("w1_idle_share", "w2_idle_share"):
    print(f"  {key:<30} {med(key):6.1%}  ({' '.join(f'{r[key]:.1%}' for r in rs)})")
json.dump({k: med(k) for k in rs[0]}, open(f"{out}/median.json", "w"), indent=1)
EOF
fi
