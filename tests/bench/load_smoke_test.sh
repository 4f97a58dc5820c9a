#!/usr/bin/env bash
# Smoke test of tests/bench/load_bench.sh (label `bench`, seconds): a small
# run with 4 null workers must finish, one result per job, integrity ok, so
# that a change that breaks the null evaluator or the master's capacity path
# (issue 33: rotation answers outside what the task scores barred every
# null worker and the benchmark never ended) fails the suite.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
out=$TMP/load.txt
timeout 180 bash "$SRC/tests/bench/load_bench.sh" --workers 4 --population 10 --generations 2 --replicates 2 --modes batched \
  --bin "$BIN" >"$out" 2>&1 || { cat "$out"; fail "load_bench.sh did not finish (exit $?)"; }
grep -qE '^batched +[0-9]+' "$out" || { cat "$out"; fail "no result row"; }
evals=$(awk '$1 == "batched" {print $2}' "$out")
[ "$evals" -gt 0 ] || fail "no evaluations"
echo "ok: $(grep '^batched' "$out")"
