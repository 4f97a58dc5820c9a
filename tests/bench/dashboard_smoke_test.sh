#!/usr/bin/env bash
# Smoke test of tests/bench/dashboard_bench.sh (label `bench`, seconds): one
# small round of each mode finishes, the dashboard answered requests and the
# ratio line is printed. The figures themselves are BENCHMARKS.md's. The sweep
# lasts about 4 s, so that on a loaded machine the poller (an interpreter
# that starts with the server) still sends requests before it ends.
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?}
SRC=${ERCS_SOURCE_DIR:?}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
ERCS_BIN_DIR=$BIN timeout 180 bash "$SRC/tests/bench/dashboard_bench.sh" --rounds 1 --population 10 --generations 15 \
  --seconds 4 >"$out" 2>&1 || { cat "$out"; fail "dashboard_bench.sh did not finish"; }
cat "$out"
grep -q "^median wall: plain [0-9]* ms, polled [0-9]* ms; ratio [0-9.]*;" "$out" || fail "no ratio line"
grep -q "polled [0-9]* ms ([1-9][0-9]* requests" "$out" || fail "the dashboard answered no request"
echo "ok: the dashboard bench runs"
