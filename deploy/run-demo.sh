#!/usr/bin/env bash
# The main job: set everything up, then run the demo sweep on a local master
# with one worker per core, and print the best result per experiment.
# Builds only the three binaries the demo and its next steps use (the tests
# and benchmarks are left for deploy/run-tests.sh). ercs-worker carries the
# replay command, so its build bundles the HTML viewer with npm (viewer/);
# it is kept so that `ercs-worker replay` and `ercs-query report` work on
# the demo's results, and so that build/ keeps the one configuration
# run-tests.sh uses (-DERCS_BUILD_VIEWER=OFF would stick in its cache).
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh --build-only
deploy/build.sh --targets "ercs-master ercs-worker ercs-query"
# A fresh demo database each time (a previous one is kept as demo.db.old);
# set ERCS_DEMO_DB to resume or keep a database of your own.
db=${ERCS_DEMO_DB:-demo.db}
if [ -z "${ERCS_DEMO_DB:-}" ] && [ -e "$db" ]; then
  for f in "$db" "$db-wal" "$db-shm"; do
    if [ -e "$f" ]; then mv -f "$f" "${f/demo.db/demo.db.old}"; fi
  done
fi
build/bin/ercs-master run --sweep deploy/sweeps/demo.toml --db "$db" --local-workers "$(nproc)"
echo
echo "results are in $db; try:"
echo "  build/bin/ercs-query --db $db best                      # each experiment's best"
echo "  build/bin/ercs-query --db $db report --out demo-report  # the report's Chapter 4 as a page: demo-report/index.html"
echo "  build/bin/ercs-worker replay --db $db --experiment 0 --out gait-0   # a champion's gait: gait-0.html"
echo "  build/bin/ercs-query --db $db serve                     # the live dashboard at http://127.0.0.1:8765/"
