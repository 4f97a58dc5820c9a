#!/usr/bin/env bash
# How cost grows: (1) one evaluation against the number of parts, for
# generated snake and starfish families (ercs-bench-growth, medians of
# repetitions); (2) a small sweep's wall time against the population size.
#
#   tests/bench/growth_bench.sh [--parts 2,5,10,20,50,100,200] [--families snake,starfish]
#       [--repetitions 5] [--populations "10 20 40 80"] [--generations 3]
#       [--workers N] [--only parts|sweep] [--out DIR]
#
# (1) prints CPU time per evaluation and per physics step, the marginal cost
#     per part between consecutive sizes (flat when growth is linear) and the
#     exponent k of cost ~ parts^k over the sizes from 9 parts up (k <= 1.1
#     is called linear; small bodies carry a fixed per-step cost).
# (2) runs tests/bench/growth.toml's experiments (4: snake-1, starfish-0 x
#     level, rotation) at each population with N local workers and prints wall
#     time, evaluations and wall time per evaluation: linear in the population
#     when wall / evaluation is flat (beyond the fixed startup).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
PARTS=2,5,10,20,50,100,200
FAMILIES=snake,starfish
REPETITIONS=5
POPULATIONS="10 20 40 80"
GENERATIONS=3
WORKERS=$(nproc)
ONLY=""
OUT=""
MIN_TIME=0.5
while [ $# -gt 0 ]; do
  case $1 in
    --parts) PARTS=$2; shift 2 ;;
    --families) FAMILIES=$2; shift 2 ;;
    --repetitions) REPETITIONS=$2; shift 2 ;;
    --min-time) MIN_TIME=$2; shift 2 ;;
    --populations) POPULATIONS=$2; shift 2 ;;
    --generations) GENERATIONS=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --only) ONLY=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "usage: $0 [--parts LIST] [--families LIST] [--repetitions R] [--min-time S] [--populations \"P...\"] [--generations G] [--workers N] [--only parts|sweep] [--out DIR]" >&2; exit 2 ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-growth.XXXXXX)}
mkdir -p "$OUT"

if [ "$ONLY" != sweep ]; then
  echo "evaluation cost vs parts: families $FAMILIES, parts $PARTS, $REPETITIONS repetitions (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  "$BIN/ercs-bench-growth" --parts="$PARTS" --families="$FAMILIES" \
    --benchmark_repetitions="$REPETITIONS" --benchmark_min_time="$MIN_TIME" \
    --benchmark_format=json --benchmark_out="$OUT/parts.json" --benchmark_out_format=json >/dev/null
  python3 - "$OUT/parts.json" <<'EOF'
import json, math, sys
rows = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    # medians of the repetitions (or the single run)
    if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
        continue
    name = b["run_name"] if "run_name" in b else b["name"]
    if b.get("run_type") == "iteration" and b.get("repetitions", 1) > 1:
        continue
    _, family, parts = name.split("/")[:3]
    rows.setdefault(family, []).append(b)
for family, bs in rows.items():
    bs.sort(key=lambda b: b["parts"])
    print(f"\n{family}: {'parts':>6}{'spines':>7}{'cpu ms/eval':>12}{'us/step':>9}{'us/step/part':>13}{'marginal us/part':>17}{'valid':>6}")
    prev = None
    for b in bs:
        marg = f"{(b['us_per_step'] - prev['us_per_step']) / (b['parts'] - prev['parts']):17.3f}" if prev else f"{'-':>17}"
        print(f"{'':{len(family) + 2}}{int(b['parts']):>6}{int(b['spines']):>7}{b['cpu_time']:>12.2f}"
              f"{b['us_per_step']:>9.1f}{b['us_per_step'] / b['parts']:>13.3f}{marg}{b['valid']:>6.0%}")
        prev = b
    # cost ~ parts^k between consecutive sizes (k = 1: linear, > 1: superlinear)
    big = [b for b in bs if b["parts"] >= 9]
    ks = [math.log(c["us_per_step"] / b["us_per_step"]) / math.log(c["parts"] / b["parts"])
          for b, c in zip(big, big[1:])]
    if ks:
        k = math.log(big[-1]["us_per_step"] / big[0]["us_per_step"]) / math.log(big[-1]["parts"] / big[0]["parts"])
        verdict = "linear" if k <= 1.1 else "superlinear"
        print(f"{'':{len(family) + 2}}cost ~ parts^k from {int(big[0]['parts'])} to {int(big[-1]['parts'])} parts: "
              f"k = {k:.2f} ({verdict}); per segment: " + ", ".join(f"{x:.2f}" for x in ks))
EOF
fi

if [ "$ONLY" != parts ]; then
  echo
  echo "sweep wall time vs population: populations $POPULATIONS, $GENERATIONS generations, $WORKERS workers"
  files=()
  for p in $POPULATIONS; do
    sed -e "s/^population = .*/population = $p/" -e "s/^elitism = .*/elitism = $((p / 5))/" \
        -e "s/^generations = .*/generations = $GENERATIONS/" "$HERE/growth.toml" >"$OUT/pop$p.toml"
    rm -f "$OUT/pop$p.db"*
    python3 "$HERE/sweep_probe.py" run --bin "$BIN" --sweep "$OUT/pop$p.toml" --db "$OUT/pop$p.db" \
      --workers "$WORKERS" --log "$OUT/pop$p.log" --out "$OUT/pop$p.json" >/dev/null
    files+=("$OUT/pop$p.json")
  done
  python3 - "${files[@]}" <<'EOF'
import json, sys
rs = [json.load(open(p)) for p in sys.argv[1:]]
print(f"{'population':>10}{'individuals':>12}{'evaluations':>12}{'wall s':>8}{'ms/eval':>9}{'startup s':>10}{'load':>7}")
for r in rs:
    print(f"{r['sweep_file'].rsplit('pop', 1)[1].split('.')[0]:>10}{r['individuals']:>12}{r['evaluations']:>12}"
          f"{r['wall_s']:>8.1f}{r['wall_s'] / r['evaluations'] * 1000:>9.2f}{r['startup_s']:>10.2f}{r['loadavg_start']:>7.2f}")
if len(rs) >= 2:
    n = len(rs); xs = [r["evaluations"] for r in rs]; ys = [r["wall_s"] for r in rs]
    mx, my = sum(xs) / n, sum(ys) / n
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    icept = my - slope * mx
    worst = max(abs(y - (icept + slope * x)) / y for x, y in zip(xs, ys))
    print(f"least squares: wall = {icept:.2f} s + {slope * 1000:.2f} ms * evaluations; worst relative residual "
          f"{worst:.0%} ({'close to linear' if worst < 0.15 else 'not linear'})")
EOF
fi
echo "details in $OUT"
