#!/usr/bin/env bash
# The report's full sweep (deploy/sweeps/paper.toml: 72 experiments, population
# 50, 10 generations) with N local workers: wall time, evaluations actually run
# against chromosomes bred (what the elite cache saves), peak memory of the
# master and of a worker, and the ledger's size per thousand evaluations.
#
#   tests/bench/paper_bench.sh [--workers N] [--sweep S.toml] [--out DIR]
#       [--population P --generations G] [--seconds T]
#
# Defaults: N = number of cores, the paper sweep as shipped (about 18-20 min
# on 2 cores). --population/--generations shrink the GA (elitism becomes 2P/5,
# the paper's 20 of 50) and --seconds shortens every simulation (locomotion
# and rotation): for a quick check of the tooling only, not a measurement.
# Targets: wall < 30 min (2 workers), master peak RSS < 100 MB, worker < 60 MB.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
WORKERS=$(nproc)
SWEEP=$ROOT/deploy/sweeps/paper.toml
OUT=""
POPULATION=""
GENERATIONS=""
SECONDS_SIM=""
while [ $# -gt 0 ]; do
  case $1 in
    --workers) WORKERS=$2; shift 2 ;;
    --sweep) SWEEP=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --population) POPULATION=$2; shift 2 ;;
    --generations) GENERATIONS=$2; shift 2 ;;
    --seconds) SECONDS_SIM=$2; shift 2 ;;
    *) echo "usage: $0 [--workers N] [--sweep S.toml] [--out DIR] [--population P --generations G] [--seconds T]" >&2; exit 2 ;;
  esac
done
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-paper.XXXXXX)}
mkdir -p "$OUT"
run_sweep=$SWEEP
if [ -n "$POPULATION$GENERATIONS$SECONDS_SIM" ]; then
  # a shrunken copy: same experiments, smaller GA or shorter simulations
  run_sweep=$OUT/shrunk.toml
  sed -e "s/^name = .*/name = \"bench-shrunk\"/" \
      ${POPULATION:+-e "s/^population = .*/population = $POPULATION/" -e "s/^elitism = .*/elitism = $((POPULATION * 2 / 5))/"} \
      ${GENERATIONS:+-e "s/^generations = .*/generations = $GENERATIONS/"} "$SWEEP" >"$run_sweep"
  if [ -n "$SECONDS_SIM" ]; then
    grep -q '^\[simulation\]' "$run_sweep" && { echo "--seconds: $SWEEP already has [simulation]" >&2; exit 2; }
    printf '\n[simulation]\nlocomotion_seconds = %s\nrotation_seconds = %s\n' "$SECONDS_SIM" "$SECONDS_SIM" >>"$run_sweep"
  fi
fi
echo "paper sweep benchmark: $run_sweep, $WORKERS workers -> $OUT (started $(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg))"
rm -f "$OUT/paper.db"*
python3 "$HERE/sweep_probe.py" run --bin "$BIN" --sweep "$run_sweep" --db "$OUT/paper.db" \
  --workers "$WORKERS" --log "$OUT/master.log" --out "$OUT/paper.json" >/dev/null
python3 - "$OUT/paper.json" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
saved = r["results_reused"] / r["individuals"] if r["individuals"] else 0
print(f"""
experiments            {r['experiments']}
wall time              {r['wall_s']:.1f} s = {r['wall_s'] / 60:.2f} min   (target < 30 min with 2 workers: {'met' if r['wall_s'] < 1800 else 'MISSED'})
chromosomes bred       {r['individuals']}
evaluations run        {r['evaluations']}   (elite cache saved {r['results_reused']}, {saved:.1%})
evaluations/s          {r['evals_per_s']:.2f}   (mean Evaluate() {r['mean_eval_s']:.4f} s)
worker idle            {r['idle_share']:.1%} (wall_s based), {r['cpu_idle_share']:.1%} (CPU based)
startup / tail         {r['startup_s']:.2f} s / {r['tail_s']:.2f} s
master peak RSS        {r['master_peak_rss_mb']:.1f} MB   (target < 100 MB: {'met' if r['master_peak_rss_mb'] < 100 else 'MISSED'})
worker peak RSS        {r['worker_peak_rss_mb']:.1f} MB   (target < 60 MB: {'met' if r['worker_peak_rss_mb'] < 60 else 'MISSED'})
ledger                 {r['db_bytes'] / 1e6:.2f} MB, {r['db_bytes_per_1000_evals'] / 1e6:.3f} MB per 1000 evaluations
load average           {r['loadavg_start']:.2f} at start, {r['loadavg_end']:.2f} at end""")
EOF
echo "details: $OUT/paper.json, log $OUT/master.log"
