#!/usr/bin/env bash
# Runs that must be refused are refused clearly, and write nothing.
source "$(dirname "$0")/lib.sh"

# A malformed sweep file: file, line and field named; no database created.
printf 'name = "bad"\nseed = 1\nmorphologies = ["snake-1"]\ntasks = ["level"]\n[ga]\npopulation = -3\n' >"$TMP/bad.toml"
set +e
"$BIN/ercs-master" run --sweep "$TMP/bad.toml" --db "$TMP/bad.db" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "malformed sweep: exit $rc, expected 2"
grep -q "bad.toml:6: field 'ga.population'" "$TMP/err.log" || fail "error does not name file, line and field: $(cat "$TMP/err.log")"
[ ! -e "$TMP/bad.db" ] || fail "a refused run created the database"

# An unknown command is named, by the master and by the query tool.
set +e
"$BIN/ercs-master" frobnicate 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown master command: exit $rc, expected 2"
grep -qF "ercs-master: unknown command 'frobnicate' (expected run, check, panel or keygen)" "$TMP/err.log" ||
  fail "the master does not name the unknown command: $(cat "$TMP/err.log")"
set +e
"$BIN/ercs-query" --db "$TMP/none.db" frobnicate 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown query command: exit $rc, expected 2"
grep -qF "ercs-query: unknown command 'frobnicate' (expected one of: sweeps," "$TMP/err.log" ||
  fail "ercs-query does not name the unknown command: $(cat "$TMP/err.log")"

# An unknown morphology is named.
printf 'name = "x"\nseed = 1\nmorphologies = ["snake-42"]\ntasks = ["level"]\n' >"$TMP/unknown.toml"
set +e
"$BIN/ercs-master" run --sweep "$TMP/unknown.toml" --db "$TMP/u.db" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown morphology: exit $rc"
grep -q "snake-42" "$TMP/err.log" || fail "unknown morphology not named"

# A second master on a database in use is refused, and the first is unharmed.
# The first has no workers, so it waits with the database held.
first_port=$(free_port)
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/busy.db" --bind "tcp://127.0.0.1:$first_port" \
  >>"$TMP/first.log" 2>&1 & first=$!
PIDS+=("$first")
for _ in $(seq 1 100); do grep -q "listening" "$TMP/first.log" && break; sleep 0.1; done
set +e
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/busy.db" --bind "tcp://127.0.0.1:$(free_port)" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "second master: exit $rc, expected 2"
grep -q "in use by another master" "$TMP/err.log" || fail "no clear message: $(cat "$TMP/err.log")"
# Another master on the first's address: refused before its database exists.
set +e
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/port.db" --bind "tcp://127.0.0.1:$first_port" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "address in use: exit $rc, expected 2"
grep -q "cannot bind tcp://127.0.0.1:$first_port" "$TMP/err.log" || fail "address in use not named: $(cat "$TMP/err.log")"
[ ! -e "$TMP/port.db" ] || fail "a master refused for its address created its database"
# SIGTERM stops the first cleanly (status 130, resumable); then it finishes.
kill -TERM "$first"
set +e
wait "$first"; rc=$?
set -e
[ $rc -eq 130 ] || fail "SIGTERM: exit $rc, expected 130"
run_sweep "$TMP/busy.db" 1 || fail "resuming after SIGTERM failed"

# The same sweep name with other settings is refused.
sed 's/seed = 7/seed = 8/' "$SWEEP" >"$TMP/other.toml"
set +e
"$BIN/ercs-master" run --sweep "$TMP/other.toml" --db "$TMP/busy.db" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "changed settings: exit $rc"
grep -q "other settings" "$TMP/err.log" || fail "no clear message: $(cat "$TMP/err.log")"

# A database from a newer schema is refused untouched.
cp "$TMP/busy.db" "$TMP/newer.db"
sqlite3 "$TMP/newer.db" "PRAGMA user_version = 99;"
sum=$(sha256sum <"$TMP/newer.db")
set +e
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$TMP/newer.db" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "newer schema: exit $rc"
grep -q "newer" "$TMP/err.log" || fail "no clear message: $(cat "$TMP/err.log")"
[ "$(sha256sum <"$TMP/newer.db")" = "$sum" ] || fail "the refused run changed the database"

# Bad flags.
set +e
"$BIN/ercs-master" run --sweep "$SWEEP" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "missing --db: exit $rc"
echo "ok: all refusals clear"
