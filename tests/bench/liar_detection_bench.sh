#!/usr/bin/env bash
# The rare liar over 10 seeded runs (BENCHMARKS.md, "Verification"): a worker
# of three multiplying 1 fitness in 25 by 0.99; how often it is caught and
# whether every caught run exports exactly the fault-free run. The test
# (tests/faults/rare_liar_test.sh) runs 3 of these.
#   bash tests/bench/liar_detection_bench.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
ERCS_BIN_DIR=$build/bin ERCS_SOURCE_DIR=$root ERCS_LIAR_RUNS=10 bash "$root/tests/faults/rare_liar_test.sh"
