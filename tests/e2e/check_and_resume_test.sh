#!/usr/bin/env bash
# `ercs-master check` finds mistakes before a run (nothing written), and
# `run --resume` never starts a sweep that is not already in the database.
source "$(dirname "$0")/lib.sh"

# A valid sweep: exit 0, a summary naming every morphology, no database made.
"$BIN/ercs-master" check --sweep "$SWEEP" >"$TMP/check.out" 2>"$TMP/check.log" || fail "check of a valid sweep failed"
grep -q "sweep 'tiny' is valid: 2 morphologies x 2 tasks x 1 replicate(s) = 4 experiments" "$TMP/check.out" ||
  fail "no summary: $(cat "$TMP/check.out")"
grep -q "snake-1: 4 genes" "$TMP/check.out" || fail "no gene count: $(cat "$TMP/check.out")"

# A bad field: exit 2 with file, line and field.
printf 'name = "x"\nseed = 1\nmorphologies = ["snake-1"]\ntasks = ["level"]\n[ga]\npopulation = -3\n' >"$TMP/bad.toml"
rc=0; "$BIN/ercs-master" check --sweep "$TMP/bad.toml" >"$TMP/check.out" 2>"$TMP/check.log" || rc=$?
[ $rc -eq 2 ] || fail "bad sweep: exit $rc, expected 2"
grep -q "bad.toml:6: field 'ga.population'" "$TMP/check.log" || fail "no file:line:field: $(cat "$TMP/check.log")"

# A morphology file that does not exist is named.
printf 'name = "x"\nseed = 1\nmorphologies = ["no/such.ercs"]\ntasks = ["level"]\n' >"$TMP/missing.toml"
rc=0; "$BIN/ercs-master" check --sweep "$TMP/missing.toml" >"$TMP/check.out" 2>"$TMP/check.log" || rc=$?
[ $rc -eq 2 ] || fail "missing morphology: exit $rc, expected 2"
grep -q "morphology 'no/such.ercs'" "$TMP/check.log" || fail "morphology not named: $(cat "$TMP/check.log")"

# --resume on a path with no database: exit 2, nothing created.
rc=0; run_sweep "$TMP/typo.db" 1 --resume || rc=$?
[ $rc -eq 2 ] || fail "--resume without a database: exit $rc, expected 2"
[ ! -e "$TMP/typo.db" ] || fail "--resume created $TMP/typo.db"
grep -q -- "--resume: database $TMP/typo.db does not exist" "$TMP/master.log" || fail "no clear message: $(tail -3 "$TMP/master.log")"

# A finished sweep; check with --db says run would resume it (read-only, the file unchanged).
run_sweep "$TMP/done.db" 1 || fail "first run failed"
sum=$(sha256sum <"$TMP/done.db")
"$BIN/ercs-master" check --sweep "$SWEEP" --db "$TMP/done.db" >"$TMP/check.out" 2>"$TMP/check.log" || fail "check --db failed"
grep -q "holds sweep 'tiny' with the same settings; \`run\` would resume it" "$TMP/check.out" || fail "$(cat "$TMP/check.out")"
[ "$(sha256sum <"$TMP/done.db")" = "$sum" ] || fail "check --db changed the database"

# --resume on a database that holds another sweep: refused, untouched.
sed 's/^name = "tiny"/name = "other"/' "$SWEEP" >"$TMP/other.toml"
rc=0; "$BIN/ercs-master" run --sweep "$TMP/other.toml" --db "$TMP/done.db" --resume \
  --bind "tcp://127.0.0.1:$(free_port)" >>"$TMP/master.log" 2>&1 || rc=$?
[ $rc -eq 2 ] || fail "--resume of a sweep not in the database: exit $rc, expected 2"
grep -q "holds no sweep named 'other'" "$TMP/master.log" || fail "no clear message: $(tail -3 "$TMP/master.log")"
[ "$(sha256sum <"$TMP/done.db")" = "$sum" ] || fail "a refused --resume changed the database"

# --resume of the sweep it holds: accepted (already finished: exit 0, nothing evaluated again).
run_sweep "$TMP/done.db" 1 --resume || fail "--resume of the stored sweep failed"
echo "check and --resume behave"
