#!/usr/bin/env bash
# Verification: three workers, one of them wrong by one bit (ercs-worker
# serve --fault-perturb-fitness moves every valid fitness by one ulp). With
# [verification] fraction = 0.3 some of its results are run again on other
# workers and compared bit for bit; the first mismatch that two workers
# outvote quarantines it for the rest of the sweep, every result it stored
# is run again elsewhere and replaced, and the export equals the fault-free
# one (made with one worker and the default fraction: verification never
# changes what is exported). Its identity is the only one quarantined.
source "$(dirname "$0")/lib.sh"
use_reference

# the suite's sweep with a larger share verified, so that the liar is
# caught early (0.7^n of missing it after n results)
sed 's/^\[ga\]/[verification]\nfraction = 0.3\n\n[ga]/' "$SWEEP" >"$TMP/faults.toml"
grep -q "^fraction = 0.3" "$TMP/faults.toml" || fail "could not add [verification] to the sweep"
SWEEP=$TMP/faults.toml

db=$TMP/verify.db
# The liar works alone first, so that it has stored results before anyone
# can check it (a result chosen for verification waits for another worker):
# without this, under a sanitizer the honest workers could outrun it and
# catch its first result before it had stored any.
start_sweep "$db" 0
"$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --enable-test-faults --fault-perturb-fitness \
  >"$TMP/liar.log" 2>&1 &
LIAR=$!
PIDS+=("$LIAR")
liar=$(worker_name "$LIAR")
liar_stored() { [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$liar'" 2>/dev/null || echo 0)" -ge 5 ]; }
wait_until 120 "the liar to store 5 results" liar_stored
for i in 1 2; do
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" >"$TMP/honest$i.log" 2>&1 &
  PIDS+=("$!")
done
wait_exit "$MASTER" 300
[ "$RC" -eq 0 ] || fail "master exited with $RC"
kill "$LIAR" 2>/dev/null || true

finish_against_reference "$db"
[ "$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")" = "$liar" ] ||
  fail "quarantined: '$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")', expected the liar $liar"
[ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$liar'")" -eq 0 ] ||
  fail "results of the liar are still stored"
corrected=$(stat "$db" results_corrected)
[ "$corrected" -ge 1 ] || fail "no stored result was corrected: the liar committed nothing, the case tests nothing"
[ "$(stat "$db" verification_mismatches)" -ge 1 ] || fail "no mismatch recorded"
[ "$(stat "$db" workers_quarantined)" -eq 1 ] || fail "workers_quarantined is not 1"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "a job was quarantined"
grep -q "worker $liar is quarantined for the rest of this sweep" "$TMP/master.log" || fail "no quarantine line"
# every job whose stored result the liar had is recorded as run again
[ "$(sql "$db" "SELECT count(*) FROM verifications WHERE purpose = 'rerun' AND first_worker = '$liar'")" -ge 1 ] ||
  fail "no re-run of the liar's results recorded"
echo "ok: liar $liar quarantined, $corrected stored result(s) corrected, export identical"
