#!/usr/bin/env bash
# The body search (issue 30): tests/e2e/bodies.toml, 8 bodies x 3 outer
# generations, each an inner GA of 50 evaluations at level. The same file
# gives the same bodies and the same export of every outer generation's
# sweep with 1 worker, with 2 workers, and after a kill -9 of the master in
# the middle of outer generation 1 and a resume; elites carried to the next
# generation take their results from the earlier sweep instead of running.
source "$(dirname "$0")/lib.sh"
SWEEP=$SRC/tests/e2e/bodies.toml

exports() {  # exports DB OUT: every outer generation's export, concatenated
  local db=$1 out=$2 g
  : >"$out"
  for g in 0 1 2; do
    echo "== bodies.g$g" >>"$out"
    "$BIN/ercs-query" --db "$db" --sweep "bodies.g$g" export --csv >>"$out" || fail "export of bodies.g$g of $db"
  done
}

# run_sweep logs to master.log (stdout and stderr): one copy per run
: >"$TMP/master.log"
run_sweep "$TMP/one.db" 1 || fail "the 1-worker body search failed"
cp "$TMP/master.log" "$TMP/one.out"
exports "$TMP/one.db" "$TMP/one.csv"
[ "$(grep -c "^body search 'bodies' outer generation" "$TMP/one.out")" -eq 3 ] || fail "not 3 outer generations"
[ "$(wc -l <"$TMP/one.csv")" -gt 100 ] || fail "the export is suspiciously short"
grep -q "reused [0-9]* results from sweep 'bodies.g0'" "$TMP/one.out" || fail "no elite reused its results"
# the lineage: 24 bodies, each last one's ancestors back to generation 0, and
# any body as an .ercs file that ercs-worker accepts
"$BIN/ercs-query" --db "$TMP/one.db" bodies >"$TMP/one.bodies" || fail "ercs-query bodies failed"
[ "$(grep -c "^bodies " "$TMP/one.bodies")" -eq 24 ] || fail "ercs-query bodies lists $(grep -c "^bodies " "$TMP/one.bodies") bodies, not 24"
last=$(awk '$1 == "bodies" { b = $4 } END { print b }' "$TMP/one.bodies")
"$BIN/ercs-query" --db "$TMP/one.db" lineage "$last" >"$TMP/lineage.txt" || fail "ercs-query lineage failed"
head -1 "$TMP/lineage.txt" | grep -q "^generation 2 .*$last" || fail "the lineage does not start at $last"
tail -1 "$TMP/lineage.txt" | grep -q "^generation 0 " || fail "the lineage does not reach generation 0"
"$BIN/ercs-query" --db "$TMP/one.db" body "$last" >"$TMP/body.ercs" || fail "ercs-query body failed"
"$BIN/ercs-worker" describe --morphology "$TMP/body.ercs" | grep -q "\"name\":\"$last\"" ||
  fail "ercs-worker describe does not accept the exported body"

: >"$TMP/master.log"
run_sweep "$TMP/two.db" 2 || fail "the 2-worker body search failed"
cp "$TMP/master.log" "$TMP/two.out"
exports "$TMP/two.db" "$TMP/two.csv"
cmp "$TMP/one.csv" "$TMP/two.csv" || fail "1 and 2 workers give different exports"
diff <(grep "^  body-" "$TMP/one.out") <(grep "^  body-" "$TMP/two.out") || fail "1 and 2 workers bred other bodies"
"$BIN/ercs-query" --db "$TMP/two.db" bodies | cmp - "$TMP/one.bodies" || fail "1 and 2 workers stored other lineages"

# kill -9 of the master once outer generation 1 has results, then resume
: >"$TMP/master.log"
start_sweep "$TMP/kill.db" 2
has_g1() { [ -f "$TMP/kill.db" ] && [ "$(sqlite3 -readonly -cmd ".timeout 5000" "$TMP/kill.db" \
  "SELECT count(*) FROM evaluations v JOIN jobs j ON j.id = v.job_id JOIN sweeps s ON s.id = j.sweep_id
   WHERE s.name = 'bodies.g1'" 2>/dev/null || echo 0)" -ge 20 ]; }
for _ in $(seq 1 1200); do has_g1 && break; sleep 0.1; done
has_g1 || fail "outer generation 1 never started"
kill -9 "$MASTER"
wait "$MASTER" 2>/dev/null || true
pkill -9 -f "ercs-worker serve --connect tcp://127.0.0.1:$PORT" 2>/dev/null || true
run_sweep "$TMP/kill.db" 2 || fail "the resumed body search failed"
exports "$TMP/kill.db" "$TMP/kill.csv"
cmp "$TMP/one.csv" "$TMP/kill.csv" || fail "the export after a kill -9 and a resume differs"
"$BIN/ercs-query" --db "$TMP/kill.db" bodies | cmp - "$TMP/one.bodies" || fail "the lineage after a resume differs"
# a body past the rules is refused by check and run (exit 2), naming the
# body and the rule, and nothing is written
sed 's/^\[body_search\]/[body_search]\nmax_parts = 20/' "$SWEEP" >"$TMP/capped.toml"
set +e
"$BIN/ercs-master" check --sweep "$TMP/capped.toml" >"$TMP/check.out" 2>&1
rc=$?
SWEEP=$TMP/capped.toml run_sweep "$TMP/capped.db" 1
run_rc=$?
set -e
[ "$rc" -eq 2 ] && [ "$run_rc" -eq 2 ] || fail "a body over the part cap: check exited $rc, run $run_rc (expected 2)"
grep -q "body insect-1: 42 parts, more than the cap of 20" "$TMP/check.out" || fail "check does not name the body and the rule"
grep -q "body insect-1: 42 parts, more than the cap of 20" "$TMP/master.log" || fail "run does not name the body and the rule"
[ ! -e "$TMP/capped.db" ] || fail "a refused body search created its database"
echo "ok: 3 outer generations of 8 bodies; the same export with 1 and 2 workers and after a kill -9 of the master"
