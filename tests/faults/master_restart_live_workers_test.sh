#!/usr/bin/env bash
# Master restart under live workers: two workers started on their own
# (`ercs-worker serve --connect tcp://127.0.0.1:PORT`), the master kill -9'd
# mid-sweep and started again on the same port. The workers notice the
# silence (liveness x heartbeat), reconnect by themselves with a fresh Hello
# and finish the sweep: nobody restarts them, so they keep their pids, and
# both join the new master and deliver results to it. The export equals the
# fault-free run's.
#
# "Delivered after the restart" is shown from the ledger: while the second
# master runs we sample which worker holds which lease (job, attempt); a
# committed evaluation with that job and attempt can only be that worker's.
source "$(dirname "$0")/lib.sh"
use_reference
total=$(stat "$REF_DB" evaluations)
db=$TMP/restart.db
PORT=$(free_port)
endpoint=tcp://127.0.0.1:$PORT

# start_master LOG: the master without local workers, on the fixed port
start_master() {
  "$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "$endpoint" >"$1" 2>&1 &
  MASTER=$!
  PIDS+=("$MASTER")
  wait_until 30 "the master to listen on $endpoint" grep -qF "listening on $endpoint" "$1"
}

start_master "$TMP/master1.log"
workers=()
for i in 1 2; do
  "$BIN/ercs-worker" serve --connect "$endpoint" >"$TMP/worker$i.log" 2>&1 &
  workers+=($!)
  PIDS+=($!)
done
wait_until 60 "a third of the results" evaluations_at_least "$db" $((total / 3))
kill -9 "$MASTER"
wait "$MASTER" 2>/dev/null || true
committed=$(stat "$db" evaluations)
leased_at_kill=$(sql "$db" "SELECT count(*) FROM jobs WHERE state = 1")
for w in "${workers[@]}"; do kill -0 "$w" 2>/dev/null || fail "worker $w died with the master"; done

# the same port again (a kill -9'd listener leaves nothing bound)
start_master "$TMP/master2.log"
: >"$TMP/leases"
while kill -0 "$MASTER" 2>/dev/null; do
  sql "$db" "SELECT id || ' ' || attempts || ' ' || lease_worker FROM jobs WHERE state = 1" >>"$TMP/leases" 2>/dev/null || true
  sleep 0.1
done
RC=0
wait "$MASTER" || RC=$?
[ "$RC" -eq 0 ] || fail "the restarted master exited with $RC"
grep -qF "experiments, resuming" "$TMP/master2.log" || fail "the second master did not resume"
# the workers were never restarted: they are still our children and end with
# the master's bye
for w in "${workers[@]}"; do
  wait_exit "$w" 30
  [ "$RC" -eq 0 ] || fail "worker $w exited with $RC (expected 0 after the master's bye)"
done

for w in "${workers[@]}"; do
  name=$(worker_name "$w")
  grep -qF "worker $name joined" "$TMP/master2.log" || fail "worker $name never joined the restarted master"
  grep -qF "worker $name joined" "$TMP/master1.log" || fail "worker $name never joined the first master"
  delivered=0
  while read -r job attempt holder; do
    [ "$holder" = "$name" ] || continue
    [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE job_id = $job AND attempt = $attempt")" -eq 1 ] &&
      delivered=$((delivered + 1))
  done < <(sort -u "$TMP/leases")
  [ "$delivered" -ge 1 ] || fail "worker $name delivered no result to the restarted master"
  echo "worker $name (same pid throughout) delivered $delivered sampled result(s) after the restart"
done

finish_against_reference "$db"
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "$(stat "$db" evaluations) evaluations, expected $total"
# a worker's result for a lease of the killed master can still arrive (the
# job was requeued at restart): at most one per lease outstanding at the kill
dups=$(stat "$db" duplicates)
[ "$dups" -le "$leased_at_kill" ] || fail "$dups duplicates, more than the $leased_at_kill leases outstanding at the kill"
echo "ok: master killed after $committed of $total results; the workers reconnected by themselves; same export"
