#!/usr/bin/env bash
# Master capacity: one ercs-master feeding N `ercs-worker serve --null-evaluator`
# processes on loopback (the null evaluator answers at once, so the master's
# dispatch, commit and acknowledgement path is all that is measured), with the
# ledger at synchronous=FULL. Runs the same sweep with commit batching on and
# off, side by side, and checks that every result was stored exactly once.
#
#   tests/bench/load_bench.sh [--workers 64] [--population 200] [--generations 10]
#                             [--replicates 1] [--capacity 1] [--prefetch 1]
#                             [--modes "batched unbatched"] [--bin build/bin]
#
# --replicates R runs 72 x R experiments (720 with R = 10).
#
# Prints one line per mode: evaluations, master wall time, steady rate
# (evaluations between the first and the last commit, from committed_at), the
# master's CPU time per result (user + system) and what that gives with a
# core of its own (results per master core-second: on this machine the null
# workers share the master's cores), and the master's peak RSS. Exit 1 if a check fails. PERF_OUT=PREFIX records the
# master's CPU profile per mode with perf (PREFIX-MODE.data; `perf report -i`).
set -euo pipefail
cd "$(dirname "$0")/../.."
WORKERS=64 POPULATION=200 GENERATIONS=10 REPLICATES=1 CAPACITY=1 PREFETCH=1 MODES="batched unbatched" BIN=build/bin
while [ $# -gt 0 ]; do
  case $1 in
    --workers) WORKERS=$2; shift 2 ;;
    --population) POPULATION=$2; shift 2 ;;
    --generations) GENERATIONS=$2; shift 2 ;;
    --replicates) REPLICATES=$2; shift 2 ;;
    --capacity) CAPACITY=$2; shift 2 ;;
    --prefetch) PREFETCH=$2; shift 2 ;;
    --modes) MODES=$2; shift 2 ;;
    --bin) BIN=$2; shift 2 ;;
    *) echo "load_bench.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
BIN=$(cd "$BIN" && pwd)
TMP=$(mktemp -d /tmp/ercs-load.XXXXXX)
WPIDS=()
cleanup() {
  for p in "${WPIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  rm -rf "$TMP"
}
trap cleanup EXIT

cat >"$TMP/load.toml" <<EOF
# null-evaluator load sweep: 72 x $REPLICATES experiments
name = "load"
seed = 7
replicates = $REPLICATES
morphologies = ["snake-0", "snake-1", "snake-2", "snake-3", "starfish-0", "starfish-1",
                "starfish-2", "starfish-3", "insect-0", "insect-1", "insect-2", "insect-3"]
tasks = ["level", "rotation", "slippery", "weighted", "unlevel", "rough"]
[ga]
population = $POPULATION
generations = $GENERATIONS
elitism = $((POPULATION / 10))
EOF

source "$(dirname "$0")/../lib.sh"  # free_port

echo "load benchmark: $WORKERS null workers (capacity $CAPACITY, prefetch $PREFETCH), $((72 * REPLICATES)) experiments x $POPULATION x $GENERATIONS," \
  "synchronous=FULL; load average $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores"
printf '%-10s %12s %10s %14s %12s %16s %12s %10s\n' mode evaluations wall_s steady_eval/s master_us/eval results/core-s master_MB duplicates
status=0
for mode in $MODES; do
  db="$TMP/$mode.db"
  port=$(free_port)
  extra=()
  [ "$mode" = unbatched ] && extra=(--no-batch-commits)
  profile=()
  [ -n "${PERF_OUT:-}" ] && profile=(perf record -F 999 -g -o "$PERF_OUT-$mode.data" --)
  /usr/bin/time -f '%e %M %U %S' -o "$TMP/$mode.time" "${profile[@]}" \
    "$BIN/ercs-master" run --sweep "$TMP/load.toml" --db "$db" --bind "tcp://127.0.0.1:$port" \
    --local-workers 0 "${extra[@]}" >"$TMP/$mode.log" 2>&1 &
  master=$!
  WPIDS=()
  for _ in $(seq 1 "$WORKERS"); do
    "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$port" --null-evaluator --capacity "$CAPACITY" --prefetch "$PREFETCH" \
      --heartbeat-ms 1000 >>"$TMP/workers.log" 2>&1 &
    WPIDS+=($!)
  done
  if ! wait "$master"; then
    echo "load_bench.sh: master ($mode) failed; its log:" >&2
    tail -20 "$TMP/$mode.log" >&2
    exit 1
  fi
  for p in "${WPIDS[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${WPIDS[@]}"; do wait "$p" 2>/dev/null || true; done
  read -r wall rss_kb user_s sys_s <"$TMP/$mode.time"
  python3 - "$db" "$mode" "$wall" "$rss_kb" "$user_s" "$sys_s" <<'EOF' || status=1
import sqlite3, sys, datetime
db, mode, wall, rss_kb = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
cpu_s = float(sys.argv[5]) + float(sys.argv[6])
c = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
evals = c.execute("SELECT count(*) FROM evaluations").fetchone()[0]
done = c.execute("SELECT count(*) FROM jobs WHERE state = 2").fetchone()[0]
jobs = c.execute("SELECT count(*) FROM jobs").fetchone()[0]
dups = c.execute("SELECT count(*) FROM events WHERE kind = 'duplicate'").fetchone()[0]
ok = c.execute("PRAGMA integrity_check").fetchone()[0]
sync = c.execute("PRAGMA journal_mode").fetchone()[0]
first, last = c.execute("SELECT min(committed_at), max(committed_at) FROM evaluations").fetchone()
t = lambda s: datetime.datetime.fromisoformat(s.replace("Z", "+00:00")).timestamp()
span = max(t(last) - t(first), 1e-3)
per_eval_us = 1e6 * cpu_s / max(evals, 1)
print(f"{mode:<10} {evals:>12} {wall:>10.2f} {evals / span:>14.0f} {per_eval_us:>12.1f} {evals / max(cpu_s, 1e-9):>16.0f} "
      f"{rss_kb / 1024:>12.1f} {dups:>10}")
problems = []
if ok != "ok": problems.append(f"integrity_check: {ok}")
if evals != done or done != jobs: problems.append(f"{evals} evaluations, {done} done jobs, {jobs} jobs: not one result per job")
if sync != "wal": problems.append(f"journal_mode {sync}")
for p in problems: print(f"  CHECK FAILED ({mode}): {p}", file=sys.stderr)
sys.exit(1 if problems else 0)
EOF
done
exit $status
