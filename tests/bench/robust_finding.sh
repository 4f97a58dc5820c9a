#!/usr/bin/env bash
# What robust training buys (issue 15's finding, docs/robustness.md): the
# paper sweep trained nominally and on K perturbed scenarios, both sets of
# champions scored on the same held-out panel, then
# tests/bench/robust_gain.py: per (task, type) the cost in nominal score and
# the gain in held-out mean and CVaR10, with 95% intervals over instances.
#
#   tests/bench/robust_finding.sh --nominal DB --robust DB [--out DIR]
#       [--sweep FILE] [--robust-sweep FILE] [--workers N]
#       [--scenarios M] [--tasks own|all] [--seed S]
#
# Defaults: deploy/sweeps/paper.toml and deploy/sweeps/paper-robust.toml, 2
# workers, a --tasks all panel of 20 scenarios. Every step resumes: a
# database that holds the finished sweep (or panel) is not run again, and an
# interrupted one continues where it stopped. Wall times go to DIR/times.txt,
# the table to DIR/robust_gain.md and its CSVs to DIR/robust_gain*.csv.
# On this 2-core machine: about 2.5 h for the K = 2 training at 240 Hz
# (72 x 500 x 2 jobs at most), about 13 min per --tasks all panel.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
NOMINAL="" ROBUST="" OUT="" WORKERS=2 M=20 TASKS=all SEED=""
SWEEP=$ROOT/deploy/sweeps/paper.toml RSWEEP=$ROOT/deploy/sweeps/paper-robust.toml
while [ $# -gt 0 ]; do
  case $1 in
    --nominal) NOMINAL=$2; shift 2 ;;
    --robust) ROBUST=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --sweep) SWEEP=$2; shift 2 ;;
    --robust-sweep) RSWEEP=$2; shift 2 ;;
    --workers) WORKERS=$2; shift 2 ;;
    --scenarios) M=$2; shift 2 ;;
    --tasks) TASKS=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    *) sed -n 2,18p "$0" >&2; exit 2 ;;
  esac
done
[ -n "$NOMINAL" ] && [ -n "$ROBUST" ] || { sed -n 2,18p "$0" >&2; exit 2; }
OUT=${OUT:-$(mktemp -d /tmp/ercs-bench-robust.XXXXXX)}
mkdir -p "$OUT"
"$BIN/ercs-master" check --sweep "$SWEEP" >/dev/null
"$BIN/ercs-master" check --sweep "$RSWEEP" >/dev/null

step() {  # NAME COMMAND...: runs it, logs to OUT/NAME.log, appends its wall time
  local name=$1 t0 rc=0; shift
  t0=$(date +%s%N)
  "$@" >>"$OUT/$name.log" 2>&1 || rc=$?
  printf '%s: %.1f s wall, exit %d: %s\n' "$name" "$(( ($(date +%s%N) - t0) / 1000000 ))e-3" "$rc" "$*" | tee -a "$OUT/times.txt"
  [ "$rc" -eq 0 ] || { echo "$name failed: $OUT/$name.log" >&2; exit 1; }
}
bind() { echo "tcp://127.0.0.1:$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"; }
panel_args=(--scenarios "$M" --tasks "$TASKS" --local-workers "$WORKERS")
[ -n "$SEED" ] && panel_args+=(--seed "$SEED")

echo "robust_finding: started $(date -u '+%F %T') UTC, $(nproc) cores; out $OUT" | tee -a "$OUT/times.txt"
step train-nominal "$BIN/ercs-master" run --sweep "$SWEEP" --db "$NOMINAL" --local-workers "$WORKERS" --bind "$(bind)"
step train-robust "$BIN/ercs-master" run --sweep "$RSWEEP" --db "$ROBUST" --local-workers "$WORKERS" --bind "$(bind)"
# the nominal sweep has no ranges of its own: it is scored with the robust sweep's
step panel-nominal "$BIN/ercs-master" panel --db "$NOMINAL" --perturbation "$RSWEEP" "${panel_args[@]}" --bind "$(bind)"
step panel-robust "$BIN/ercs-master" panel --db "$ROBUST" "${panel_args[@]}" --bind "$(bind)"
"$BIN/ercs-query" --db "$NOMINAL" --json robustness >"$OUT/nominal.json"
"$BIN/ercs-query" --db "$ROBUST" --json robustness >"$OUT/robust.json"
for db in "$NOMINAL" "$ROBUST"; do
  echo "$db: $("$BIN/ercs-query" --db "$db" --json stats | python3 -c \
    'import json,sys; d=json.load(sys.stdin); print(d["evaluations"], "evaluations,", d["verified"], "verification runs")')" |
    tee -a "$OUT/times.txt"
done
python3 "$HERE/robust_gain.py" "$OUT/nominal.json" "$OUT/robust.json" --markdown --csv "$OUT/robust_gain.csv" |
  tee "$OUT/robust_gain.md"
echo "results in $OUT"
