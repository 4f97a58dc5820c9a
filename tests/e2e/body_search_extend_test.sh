#!/usr/bin/env bash
# Extending a finished body search (issue 30 item 4): tests/e2e/bodies.toml
# run with 2 outer generations, then the same file with 3 on that database,
# gives what a fresh run of the 3-generation file gives: every outer
# generation's export and the bodies' lineage identical.
source "$(dirname "$0")/lib.sh"
SWEEP=$SRC/tests/e2e/bodies.toml
grep -q "^generations = 3$" <(sed -n '/^\[body_search\]/,$p' "$SWEEP") || fail "bodies.toml no longer has 3 outer generations"
awk '/^\[body_search\]/ {b = 1} b && /^generations = / {$0 = "generations = 2"} {print}' "$SWEEP" >"$TMP/short.toml"
"$BIN/ercs-master" run --sweep "$TMP/short.toml" --db "$TMP/extended.db" --local-workers 2 >"$TMP/short.log" 2>&1 ||
  fail "the 2-generation search failed"
[ "$("$BIN/ercs-query" --db "$TMP/extended.db" sweeps | grep -c "bodies.g")" -eq 2 ] || fail "the short search did not stop at 2 generations"
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/extended.db" --local-workers 2 >"$TMP/extend.log" 2>&1 ||
  fail "extending the search failed"
grep -q "sweep 'bodies.g0': .* resuming" "$TMP/extend.log" || fail "the extension did not read generation 0 back"
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/fresh.db" --local-workers 2 >"$TMP/fresh.log" 2>&1 ||
  fail "the fresh 3-generation search failed"
for g in 0 1 2; do
  "$BIN/ercs-query" --db "$TMP/extended.db" --sweep "bodies.g$g" export --csv >"$TMP/e$g.csv"
  "$BIN/ercs-query" --db "$TMP/fresh.db" --sweep "bodies.g$g" export --csv >"$TMP/f$g.csv"
  [ "$(wc -l <"$TMP/f$g.csv")" -gt 10 ] || fail "generation $g's export is suspiciously short"
  cmp "$TMP/e$g.csv" "$TMP/f$g.csv" || fail "outer generation $g differs between the extended and the fresh search"
done
"$BIN/ercs-query" --db "$TMP/extended.db" --json bodies >"$TMP/e.json"
"$BIN/ercs-query" --db "$TMP/fresh.db" --json bodies >"$TMP/f.json"
cmp "$TMP/e.json" "$TMP/f.json" || fail "the lineage differs between the extended and the fresh search"
echo "ok: a finished 2-generation body search extended to 3 equals a fresh 3-generation run (exports and lineage)"
