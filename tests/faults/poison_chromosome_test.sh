#!/usr/bin/env bash
# Poison chromosome: with the test-only hook `--fault crash --fault-genes G`
# every job with genes G aborts the worker that runs it. After three worker
# deaths the job is quarantined (deaths 3, the failure recorded, counted as
# invalid) and the rest of the sweep completes; no other job is struck. The
# workers prefetch (the default, 1), so a death may be ambiguous (the worker
# held two jobs): it strikes neither, and both then run alone (PROTOCOL.md,
# "Crash attribution"); the 3 strikes come from solo deaths.
#
# The right assertion on the export: a quarantined job has no evaluation, so
# the individuals carrying it are missing from the export, and the GA ranks
# them as invalid, so any generation bred from them legitimately differs from
# the fault-free run. We poison a chromosome that first appears in the LAST
# generation of one experiment (and in no other experiment): nothing is bred
# from it, so the export must equal the fault-free export minus exactly the
# rows of the individuals that carry it, byte for byte. (A poison in an
# earlier generation would change that experiment's later generations in a way
# only a second GA run could predict.)
source "$(dirname "$0")/lib.sh"
use_reference
total=$(stat "$REF_DB" evaluations)

# the victim, from the fault-free run's database
pick_victim

db=$TMP/poison.db
rc=0
run_sweep "$db" 2 --fault crash --fault-genes "${genes//;/,}" || rc=$?
# finished, with a quarantined job: exit 3, and a line that says so
[ "$rc" -eq 3 ] || fail "the poisoned sweep ended with exit $rc, not 3 (finished with a quarantined job)"
grep -qF "finished with 1 quarantined job(s)" "$TMP/master.log" || fail "no summary line for the quarantined job"
grep -qF "sweep 'faults' finished" "$TMP/master.log" || fail "the master did not report the sweep finished"

# the poisoned job: quarantined after exactly three deaths, with a reason
job=$(sql "$db" "SELECT id FROM jobs WHERE genes_text = '$genes'")
[ -n "$job" ] || fail "the poisoned genes were never a job"
read -r state deaths failure <<<"$(sql "$db" "SELECT state, deaths, failure FROM jobs WHERE id = $job" | tr '|' ' ')"
[ "$state" -eq 3 ] || fail "poisoned job $job is in state $state, not quarantined (3)"
[ "$deaths" -eq 3 ] || fail "poisoned job $job was quarantined after $deaths deaths, not 3"
[ -n "$failure" ] || fail "poisoned job $job has no failure recorded"
grep -qF "job $job quarantined after its workers died" "$TMP/master.log" || fail "no quarantine line in the log"
aborts=$(grep -c "killed by signal 6" "$TMP/master.log" || true)
# deaths with more than one lease held: no strike, the jobs run alone next
ambiguous=$(grep -cE "releasing ([2-9]|[0-9]{2,}) lease" "$TMP/master.log" || true)
[ "$aborts" -eq $((3 + ambiguous)) ] ||
  fail "$aborts workers aborted, expected 3 solo deaths + $ambiguous ambiguous one(s)"
if [ "$ambiguous" -gt 0 ]; then
  grep -qF "suspect job $job attempt" "$TMP/master.log" || fail "the poisoned job never ran alone as a suspect"
fi
# nothing else was lost, and no healthy job was struck by the poisoned one
struck=$(sql "$db" "SELECT count(*) FROM jobs WHERE id != $job AND deaths > 0")
[ "$struck" -eq 0 ] || fail "$struck healthy job(s) struck: $(sql "$db" "SELECT id, deaths FROM jobs WHERE id != $job AND deaths > 0")"
[ "$(stat "$db" quarantined)" -eq 1 ] ||
  fail "$(stat "$db" quarantined) jobs quarantined, expected 1: $(sql "$db" "SELECT id, deaths, failure FROM jobs WHERE state = 3")"
[ "$(stat "$db" evaluations)" -eq $((total - 1)) ] ||
  fail "$(stat "$db" evaluations) evaluations, expected $((total - 1)) (all but the poisoned job)"
[ "$(stat "$db" duplicates)" -eq 0 ] || fail "duplicates recorded"
[ "$(stat "$db" pending)" -eq 0 ] && [ "$(stat "$db" leased)" -eq 0 ] || fail "jobs left open"
# its individuals are still in the population, as quarantined and unevaluated
[ "$(sql "$db" "SELECT count(*) FROM v_individuals WHERE job_id = $job AND job_state = 3 AND fitness IS NULL")" \
  -eq "$(wc -l <"$TMP/poisoned.keys")" ] || fail "the poisoned individuals are not recorded as quarantined"

integrity_ok "$db"
export_csv "$db" >"$TMP/poison.csv"
cmp "$TMP/expected.csv" "$TMP/poison.csv" || {
  diff "$TMP/expected.csv" "$TMP/poison.csv" | head -20
  fail "export differs from the fault-free one minus the poisoned individuals"
}
echo "ok: job $job (generation $last) quarantined after 3 solo worker deaths ($ambiguous ambiguous death(s) struck nobody), no healthy job struck, $removed row(s) missing, the rest identical"
