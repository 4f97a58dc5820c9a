#!/usr/bin/env bash
# Smoke test of tests/bench/body_search_busy_bench.sh (label `bench`): the
# e2e suite's small body search runs under it and a busy share in (0, 1] is
# printed. The figure itself is BENCHMARKS.md's.
source "$(dirname "$0")/../lib.sh"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
ERCS_BIN_DIR=${ERCS_BIN_DIR:?} timeout 300 bash "${ERCS_SOURCE_DIR:?}/tests/bench/body_search_busy_bench.sh" \
  "$ERCS_SOURCE_DIR/tests/e2e/bodies.toml" >"$out" 2>&1 || { cat "$out"; fail "body_search_busy_bench.sh failed"; }
cat "$out"
share=$(grep -o "^busy share: [0-9.]*" "$out" | grep -o "[0-9.]*$") || fail "no busy share printed"
awk -v s="$share" 'BEGIN {exit !(s > 0 && s <= 1.0)}' || fail "busy share $share is not in (0, 1]"
echo "ok: the body search busy bench runs"
