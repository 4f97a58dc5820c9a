# Shared by the hang-poison cases (hang_deadline_test.sh, hang_timeout_test.sh):
# with the test-only hook `--fault hang --fault-genes G` every job with genes
# G never returns on the worker that runs it. hang_case MODE SWEEP_FILE
# [master args...] runs the sweep with two local workers and checks that the
# job is quarantined after exactly three strikes (solo hangs; a hang while
# the worker held a prefetched job too strikes nobody and both run alone
# next, as for crashes), that no other job is struck, and that the export
# equals the fault-free one minus the rows of the individuals that carry it.
# As in poison_chromosome_test.sh, the poison is a chromosome first bred in
# the last generation, so nothing is bred from it.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

hang_case() {
  local sweep=$1
  shift
  use_reference
  total=$(stat "$REF_DB" evaluations)
  pick_victim

  db=$TMP/hang.db
  local started=$SECONDS
  local rc=0
  SWEEP=$sweep run_sweep "$db" 2 --fault hang --fault-genes "${genes//;/,}" "$@" || rc=$?
  [ "$rc" -eq 3 ] || fail "the sweep with a hanging chromosome ended with exit $rc, not 3 (finished, 1 quarantined)"
  HANG_WALL=$((SECONDS - started))
  grep -qF "sweep 'faults' finished" "$TMP/master.log" || fail "the master did not report the sweep finished"

  job=$(sql "$db" "SELECT id FROM jobs WHERE genes_text = '$genes'")
  [ -n "$job" ] || fail "the hanging genes were never a job"
  local state deaths failure
  read -r state deaths failure <<<"$(sql "$db" "SELECT state, deaths, failure FROM jobs WHERE id = $job" | tr '|' ' ')"
  [ "$state" -eq 3 ] || fail "hanging job $job is in state $state, not quarantined (3)"
  [ "$deaths" -eq 3 ] || fail "hanging job $job was quarantined after $deaths strikes, not 3"
  [ -n "$failure" ] || fail "hanging job $job has no failure recorded"
  grep -qF "job $job quarantined after its workers died" "$TMP/master.log" || fail "no quarantine line in the log"
  local struck
  struck=$(sql "$db" "SELECT count(*) FROM jobs WHERE id != $job AND deaths > 0")
  [ "$struck" -eq 0 ] || fail "$struck healthy job(s) struck: $(sql "$db" "SELECT id, deaths FROM jobs WHERE id != $job AND deaths > 0")"
  [ "$(stat "$db" quarantined)" -eq 1 ] || fail "$(stat "$db" quarantined) jobs quarantined, expected 1"
  [ "$(stat "$db" evaluations)" -eq $((total - 1)) ] ||
    fail "$(stat "$db" evaluations) evaluations, expected $((total - 1))"
  [ "$(stat "$db" pending)" -eq 0 ] && [ "$(stat "$db" leased)" -eq 0 ] || fail "jobs left open"
  integrity_ok "$db"
  export_csv "$db" >"$TMP/hang.csv"
  cmp "$TMP/expected.csv" "$TMP/hang.csv" || {
    diff "$TMP/expected.csv" "$TMP/hang.csv" | head -20
    fail "export differs from the fault-free one minus the hanging individuals"
  }
}
