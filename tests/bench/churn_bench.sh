#!/usr/bin/env bash
# 50 churning peers for a minute (issue 29): tests/faults/churn_test.sh on a
# sweep of about 60 s on 2 workers (tests/bench/churn60.toml) instead of the
# storm sweep's 30 s. Prints the case's last line: the jobs the churners
# took, the connections, the wall time against the fault-free run's, and
# that no job was struck or quarantined and the export is the fault-free
# one (it fails otherwise). faults.churn_test is its small run.
#   tests/bench/churn_bench.sh [--rounds N]   (about 5 min a round on 2 cores)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
rounds=1
while [ $# -gt 0 ]; do
  case $1 in
    --rounds) rounds=${2:?--rounds needs a number}; shift 2 ;;
    *) echo "churn_bench.sh: unknown argument '$1' (known: --rounds N)" >&2; exit 2 ;;
  esac
done
export ERCS_BIN_DIR=${ERCS_BIN_DIR:-$root/build/bin} ERCS_SOURCE_DIR=$root
export CHURN_SWEEP=$here/churn60.toml
for r in $(seq 1 "$rounds"); do
  echo "round $r: $(date -u +%FT%TZ)"
  bash "$root/tests/faults/churn_test.sh" 2>&1 | grep -E "^(ok|FAIL)|fail" || { echo "round $r failed"; exit 1; }
done
