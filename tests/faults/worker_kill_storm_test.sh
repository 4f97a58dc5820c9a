#!/usr/bin/env bash
# Worker kill storm: at least 20 kill -9 of random local workers at random
# moments of one sweep (tests/faults/storm.toml, long enough to outlast
# them). The master's --local-workers launcher restarts them, the jobs they
# held are requeued, and the sweep ends with the fault-free export.
#
# A job whose worker dies three times is quarantined (README, "Poison jobs do
# not stop a sweep"), which would rightly change the export. So kill_storm.py
# kills a worker only if none of its leases has two deaths yet and no pending
# job has two, and waits until the master has released the victim's leases
# (their deaths are then in the ledger) before the next: no job can reach
# three. The master heartbeats
# every 200 ms (liveness 15: still 3 s of silence before a worker is dead), so
# it notices a killed worker within about 0.2 s, when a heartbeat to it cannot
# be sent. Victims are random among the live workers, gaps random in
# 0-0.3 s; the seed is printed, ERCS_FAULTS_SEED repeats a schedule. Six
# workers, because the launcher doubles the restart delay of a worker that
# keeps dying young: spread over six, the storm costs seconds, not minutes.
FAULTS_SWEEP=$(dirname "$0")/storm.toml
REFERENCE_WORKERS=2  # when run on its own, as faults.reference_storm does
source "$(dirname "$0")/lib.sh"
use_reference
seed=${ERCS_FAULTS_SEED:-$$}
echo "kill schedule seed $seed"
total=$(stat "$REF_DB" evaluations)
db=$TMP/storm.db
kills=20
workers=6
start_sweep "$db" "$workers" --heartbeat-ms 200 --liveness 15
wait_until 60 "the first result" evaluations_at_least "$db" 1
python3 "$FAULTS_DIR/kill_storm.py" "$MASTER" "$db" "$kills" "$seed" >"$TMP/storm.log" ||
  { cat "$TMP/storm.log"; fail "fewer than $kills kills before the sweep ended (see above)"; }
cat "$TMP/storm.log"
struck=$(grep -c "holding job" "$TMP/storm.log" || true)
wait_exit "$MASTER" 180
[ "$RC" -eq 0 ] || fail "master exited with $RC"
echo "sweep finished $(grep -c . "$TMP/storm.log") kills and $SECONDS s after the start of the case"
# every killed child came back, except perhaps the last death of each
restarts=$(grep -c "restarted local worker as pid" "$TMP/master.log" || true)
[ "$restarts" -ge $((kills - workers)) ] || fail "the launcher restarted only $restarts of $kills killed workers"
finish_against_reference "$db"
# (a kill can race with the victim's last result, so requeues need not
# equal the kills that found a lease)
requeued=$(stat "$db" requeued)
[ "$struck" -ge 1 ] && [ "$requeued" -ge 1 ] || fail "no kill cost a lease ($struck found one, $requeued requeued)"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "a job was quarantined"
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "evaluation count differs from the fault-free run"
echo "ok: $kills workers killed ($struck holding a job), $restarts restarts, $requeued jobs requeued, same export"
