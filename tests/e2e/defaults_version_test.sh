#!/usr/bin/env bash
# Defaults versions: a new sweep's stored text says the version it took, and a
# sweep stored before versions existed (its text without `defaults`, version 1)
# resumes from the same file under the values it was created with, with
# nothing evaluated again, while a new database gets the newest defaults.
source "$(dirname "$0")/lib.sh"

# a weighted and a rough experiment: the tasks whose defaults differ
cat >"$TMP/scene.toml" <<'EOF'
name = "scene"
seed = 5
morphologies = ["snake-1"]
tasks = ["weighted", "rough"]
[ga]
population = 6
generations = 2
elitism = 2
[simulation]
locomotion_seconds = 2
EOF
SWEEP="$TMP/scene.toml"
{ echo "defaults = 1"; cat "$TMP/scene.toml"; } >"$TMP/scene-v1.toml"

# As a ledger from before defaults versions: run under version 1, then make
# the stored text the file verbatim, without the line.
SWEEP="$TMP/scene-v1.toml" run_sweep "$TMP/old.db" 1 || fail "run under defaults 1 failed"
export_csv "$TMP/old.db" >"$TMP/old.csv"
sqlite3 "$TMP/old.db" "UPDATE sweeps SET config_text = readfile('$TMP/scene.toml') WHERE name = 'scene'"
[ "$(sqlite3 "$TMP/old.db" "SELECT substr(config_text, 1, 6) FROM sweeps")" = "name =" ] || fail "stored text not replaced"

# check and run with the file that does not say its version: the stored sweep's
"$BIN/ercs-master" check --sweep "$SWEEP" --db "$TMP/old.db" >"$TMP/check.out" 2>"$TMP/check.log" ||
  fail "check --db failed: $(cat "$TMP/check.log")"
grep -q "holds sweep 'scene' with the same settings; \`run\` would resume it" "$TMP/check.out" ||
  fail "check does not see the stored sweep as this file: $(cat "$TMP/check.out")"
: >"$TMP/master.log"
run_sweep "$TMP/old.db" 1 --resume || fail "resume of the version-1 sweep failed: $(tail -3 "$TMP/master.log")"
grep -q "finished: 0 evaluations this run" "$TMP/master.log" || fail "the resume evaluated again: $(grep finished "$TMP/master.log")"
! grep -q "extending sweep" "$TMP/master.log" || fail "the resume extended the sweep: $(grep extending "$TMP/master.log")"
export_csv "$TMP/old.db" | cmp -s - "$TMP/old.csv" || fail "the resumed export differs"

# A new database: the newest defaults, written first in the stored text, and
# other results at weighted and rough than version 1's.
run_sweep "$TMP/new.db" 1 || fail "new run failed"
first=$(sqlite3 "$TMP/new.db" "SELECT substr(config_text, 1, 12) FROM sweeps WHERE name = 'scene'")
[ "$first" = "defaults = 2" ] || fail "stored text starts with '$first', expected 'defaults = 2'"
export_csv "$TMP/new.db" | cmp -s - "$TMP/old.csv" && fail "defaults 2 gave version 1's export (weight and blocks unchanged?)"
# and that sweep resumes from the same file too
: >"$TMP/master.log"
run_sweep "$TMP/new.db" 1 --resume || fail "resume of the version-2 sweep failed"
grep -q "finished: 0 evaluations this run" "$TMP/master.log" || fail "the version-2 resume evaluated again"

# A file that says another version than the stored sweep's is other settings: refused.
rc=0; SWEEP="$TMP/scene-v1.toml" run_sweep "$TMP/new.db" 1 || rc=$?
[ $rc -eq 2 ] || fail "defaults 1 on a version-2 sweep: exit $rc, expected 2"
grep -q "with other settings" "$TMP/master.log" || fail "no clear refusal: $(tail -2 "$TMP/master.log")"
echo "defaults versions: stored sweeps keep theirs, new ones take the newest"
