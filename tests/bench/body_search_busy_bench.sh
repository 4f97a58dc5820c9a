#!/usr/bin/env bash
# Body search busy share (issue 30): a body search run with N local workers;
# the share of the workers' time spent evaluating, over the whole search:
# sum of the workers' evaluation-thread time (their "evaluation threads ran
# jobs S s" lines, one per worker per outer generation) over N x the
# master's wall time. Each outer generation waits for its slowest inner
# search before the next is bred, and starts its workers again; the
# issue's target is a busy share of at least 0.95.
#
#   tests/bench/body_search_busy_bench.sh [--workers N] [SEARCH.toml]
#
# Default: 2 workers, deploy/sweeps/bodies-demo.toml (about 5 min on 2 cores).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
WORKERS=2
SEARCH=$ROOT/deploy/sweeps/bodies-demo.toml
while [ $# -gt 0 ]; do
  case $1 in
    --workers) WORKERS=$2; shift 2 ;;
    -*) echo "usage: $0 [--workers N] [SEARCH.toml]" >&2; exit 2 ;;
    *) SEARCH=$1; shift ;;
  esac
done
TMP=$(mktemp -d /tmp/ercs-body-busy.XXXXXX)
trap 'rm -rf "$TMP"' EXIT
started=$(date +%s%N)
"$BIN/ercs-master" run --sweep "$SEARCH" --db "$TMP/bodies.db" --local-workers "$WORKERS" >"$TMP/master.log" 2>&1 ||
  { echo "body_search_busy_bench.sh: the search failed; its log:" >&2; tail -20 "$TMP/master.log" >&2; exit 1; }
wall_ms=$((($(date +%s%N) - started) / 1000000))
busy=$(grep -o "evaluation threads ran jobs [0-9.]* s" "$TMP/master.log" | awk '{s += $5} END {printf "%.3f", s}')
lines=$(grep -c "evaluation threads ran jobs" "$TMP/master.log" || true)
generations=$(grep -c "body search '.*': outer generation" "$TMP/master.log" || true)
echo "body search $(basename "$SEARCH"): $generations outer generation(s), $WORKERS workers, wall $wall_ms ms," \
  "workers busy $busy s over $lines worker run(s)"
echo "busy share: $(awk -v b="$busy" -v w="$wall_ms" -v n="$WORKERS" 'BEGIN {printf "%.3f", b * 1000 / (w * n)}')" \
  "(target >= 0.95)"
