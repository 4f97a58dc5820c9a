#!/usr/bin/env bash
# The optimizers compared at equal budgets (issue 17): one sweep with
# `optimizers` as an axis, every optimizer on the same instances, tasks and
# budget (population x generations individuals per experiment), then
# tests/bench/optimizer_curves.py for best-so-far against evaluations and
# `ercs-query report` (its Optimizers compared section) in OUT/report.
#
#   tests/bench/optimizers_bench.sh [--out DIR] [--workers N]
#       [--morphologies "snake-1 starfish-1 insect-0"] [--tasks "level rotation"]
#       [--optimizers "ga ga-spine cmaes sep-cmaes"] [--replicates 5]
#       [--population 50] [--generations 10] [--seconds S]
#
# --seconds shortens every simulation (locomotion and rotation) to S seconds;
# without it the tasks run their full length (docs/simulation.md). The full
# comparison of the issue is every instance type at every task with budgets of
# 500, 1,500 and 5,000 (--generations 10, 30, 100).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
BIN=${ERCS_BIN_DIR:-$HERE/../../build/bin}
OUT="" WORKERS=$(nproc) MORPHS="snake-1 starfish-1 insect-0" TASKS="level rotation"
OPTS="ga ga-spine cmaes sep-cmaes" REPS=5 POP=50 GENS=10 SECONDS_=""
while [ $# -gt 0 ]; do
  case $1 in
    --out) OUT=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --morphologies) MORPHS=$2; shift 2 ;;
    --tasks) TASKS=$2; shift 2 ;;
    --optimizers) OPTS=$2; shift 2 ;;
    --replicates) REPS=$2; shift 2 ;;
    --population) POP=$2; shift 2 ;;
    --generations) GENS=$2; shift 2 ;;
    --seconds) SECONDS_=$2; shift 2 ;;
    *) sed -n 2,16p "$0" >&2; exit 2 ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-optimizers.XXXXXX)}
mkdir -p "$OUT"
list() { local out="" x; for x in $1; do out+="${out:+, }\"$x\""; done; echo "[$out]"; }
{
  echo "name = \"optimizers-bench\""
  echo "seed = 2017"
  echo "morphologies = $(list "$MORPHS")"
  echo "tasks = $(list "$TASKS")"
  echo "optimizers = $(list "$OPTS")"
  echo "replicates = $REPS"
  echo "[ga]"
  echo "population = $POP"
  echo "generations = $GENS"
  echo "elitism = $((POP * 2 / 5))"  # the report's 20 of 50
  if [ -n "$SECONDS_" ]; then
    echo "[simulation]"
    echo "locomotion_seconds = $SECONDS_"
    echo "rotation_seconds = $SECONDS_"
  fi
} >"$OUT/sweep.toml"
"$BIN/ercs-master" check --sweep "$OUT/sweep.toml"
t0=$(date +%s)
cpu0=$(awk '{print $14+$15+$16+$17}' /proc/$$/stat)
"$BIN/ercs-master" run --sweep "$OUT/sweep.toml" --db "$OUT/bench.db" --local-workers "$WORKERS" \
  --bind tcp://127.0.0.1:0 >"$OUT/master.log" 2>&1
wall=$(( $(date +%s) - t0 ))
evals=$("$BIN/ercs-query" --db "$OUT/bench.db" --json stats | grep -o '"evaluations": *[0-9]*' | grep -o '[0-9]*$')
cpu=$(sqlite3 -readonly "$OUT/bench.db" "SELECT printf('%.0f', SUM(wall_s)) FROM evaluations")
echo "sweep: $MORPHS x $TASKS x $OPTS x $REPS replicates, budget $((POP * GENS)) individuals per experiment," \
     "simulations ${SECONDS_:-full-length}${SECONDS_:+ s}; $WORKERS workers: $evals evaluations in $wall s wall" \
     "($cpu s of simulation)" | tee "$OUT/run.txt"
python3 "$HERE/optimizer_curves.py" "$OUT/bench.db" --out "$OUT"
# the same numbers, canonical, in the report's Optimizers compared section
"$BIN/ercs-query" --db "$OUT/bench.db" report --no-gaits --out "$OUT/report" >"$OUT/report.log" 2>&1 &&
  echo "report: $OUT/report/index.html (Optimizers compared; optimizer_summary.csv)" ||
  echo "report failed: see $OUT/report.log"
echo "results in $OUT"
