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
# the report of the last outer generation has the body search's section:
# a row per outer generation, every body, and the fittest body as champion
"$BIN/ercs-query" --db "$TMP/fresh.db" --sweep bodies.g2 report --out "$TMP/report" >"$TMP/report.log" 2>&1 ||
  fail "the report of bodies.g2 failed: $(tail -3 "$TMP/report.log")"
grep -q 'id="body-search"' "$TMP/report/index.html" || fail "the report has no body-search section"
[ "$(tail -n +2 "$TMP/report/body_generations.csv" | wc -l)" -eq 3 ] || fail "body_generations.csv has not 3 generations"
[ "$(tail -n +2 "$TMP/report/bodies.csv" | wc -l)" -eq 24 ] || fail "bodies.csv has not 8 x 3 bodies"
champion=$(python3 -c '
import json, sys
b = [x for x in json.load(open(sys.argv[1])) if x["generation"] == 2 and x["fitness"] is not None]
print(max(b, key=lambda x: (x["fitness"], -x["index"]))["body"])' "$TMP/f.json")
grep -q "The champion (the fittest body of generation 2): <b>$champion</b>" "$TMP/report/index.html" ||
  fail "the report's champion is not $champion"
# the champion's gait replays bit for bit from its generation's sweep
exp=$("$BIN/ercs-query" --db "$TMP/fresh.db" --sweep bodies.g2 --json experiments | python3 -c '
import json, sys
print(next(e["experiment"] for e in json.load(sys.stdin) if e["morphology"] == sys.argv[1]))' "$champion")
"$BIN/ercs-worker" replay --db "$TMP/fresh.db" --sweep bodies.g2 --experiment "$exp" --out "$TMP/champion" \
  >"$TMP/replay.log" 2>&1 || fail "the champion's replay failed: $(tail -3 "$TMP/replay.log")"
grep -q "fitness reproduced bit for bit" "$TMP/replay.log" || fail "the champion's replay is not bit for bit"
[ -s "$TMP/champion.gltf" ] && [ -s "$TMP/champion.svg" ] || fail "the champion's replay wrote no glTF or still"
# generation 0's report covers generation 0 only
"$BIN/ercs-query" --db "$TMP/fresh.db" --sweep bodies.g0 report --out "$TMP/report0" >/dev/null 2>&1 ||
  fail "the report of bodies.g0 failed"
[ "$(tail -n +2 "$TMP/report0/body_generations.csv" | wc -l)" -eq 1 ] || fail "generation 0's report has not 1 generation"
echo "ok: a finished 2-generation body search extended to 3 equals a fresh 3-generation run (exports and lineage); its report has the body search; its champion replays bit for bit"
