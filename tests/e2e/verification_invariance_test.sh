#!/usr/bin/env bash
# Verification never changes the export: the tiny sweep with [verification]
# fraction = 0 (only the champions are checked: what was exported before
# verification existed), fraction = 1 (every job run twice), and the default
# fraction with one worker (nothing can be checked: recorded as unverified,
# and the sweep still finishes) give byte-identical exports. The ledger
# records what was verified in each case.
source "$(dirname "$0")/lib.sh"

# with_fraction F: tiny.toml with [verification] fraction = F, into $TMP/tiny-F.toml
with_fraction() {
  sed "s/^\[ga\]/[verification]\nfraction = $1\n\n[ga]/" "$SRC/tests/e2e/tiny.toml" >"$TMP/tiny-$1.toml"
  grep -q "^fraction = $1" "$TMP/tiny-$1.toml" || fail "could not add [verification] fraction = $1"
  echo "$TMP/tiny-$1.toml"
}
q() { sqlite3 -readonly "$1" "$2"; }

SWEEP=$(with_fraction 0) run_sweep "$TMP/none.db" 2 || fail "fraction 0 run failed"
export_csv "$TMP/none.db" >"$TMP/none.csv"
experiments=$(q "$TMP/none.db" "SELECT count(*) FROM experiments")
[ "$(q "$TMP/none.db" "SELECT count(*) FROM verifications WHERE purpose <> 'champion'")" -eq 0 ] ||
  fail "fraction 0 verified more than the champions"
champions=$(q "$TMP/none.db" "SELECT count(*) FROM verifications WHERE purpose = 'champion' AND outcome = 'match'")
[ "$champions" -eq "$experiments" ] || fail "fraction 0: $champions champion(s) verified, expected $experiments"

SWEEP=$(with_fraction 1) run_sweep "$TMP/all.db" 2 || fail "fraction 1 run failed"
export_csv "$TMP/all.db" >"$TMP/all.csv"
cmp "$TMP/none.csv" "$TMP/all.csv" || fail "fraction 1 export differs from fraction 0"
done_jobs=$(q "$TMP/all.db" "SELECT count(*) FROM jobs WHERE state = 2")
matched=$(q "$TMP/all.db" "SELECT count(*) FROM verifications WHERE purpose = 'sample' AND outcome = 'match'")
[ "$matched" -eq "$done_jobs" ] || fail "fraction 1: $matched of $done_jobs jobs verified"

run_sweep "$TMP/one.db" 1 || fail "one-worker run failed"
export_csv "$TMP/one.db" >"$TMP/one.csv"
cmp "$TMP/none.csv" "$TMP/one.csv" || fail "one-worker export differs"
[ "$(q "$TMP/one.db" "SELECT count(*) FROM verifications WHERE outcome <> 'unverified'")" -eq 0 ] ||
  fail "one worker: a verification other than unverified"
[ "$(q "$TMP/one.db" "SELECT count(*) FROM verifications WHERE purpose = 'champion'")" -eq "$experiments" ] ||
  fail "one worker: not every champion was recorded as unverified"
[ "$(q "$TMP/one.db" "SELECT finished FROM sweeps")" -eq 1 ] || fail "one worker: the sweep is not finished"
echo "ok: fraction 0, fraction 1 and one worker give the same export ($matched jobs verified at fraction 1)"
