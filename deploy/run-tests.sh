#!/usr/bin/env bash
# The whole test suite: set everything up, build, run every ctest test.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
deploy/build.sh
cd build
ctest --output-on-failure --timeout 600 -j2 "$@"
