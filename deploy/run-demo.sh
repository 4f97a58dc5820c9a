#!/usr/bin/env bash
# The main job: set everything up, then run the demo sweep on a local master
# with one worker per core, and print the best result per experiment.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
db=${ERCS_DEMO_DB:-demo.db}
build/bin/ercs-master run --sweep deploy/sweeps/demo.toml --db "$db" --local-workers "$(nproc)"
echo
echo "results are in $db; try: build/bin/ercs-query --db $db best"
