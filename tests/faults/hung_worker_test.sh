#!/usr/bin/env bash
# Hung worker: SIGSTOP a worker while it holds a job, for longer than the job
# deadline (`ercs-master run --job-deadline`). The lease passes its deadline,
# the job is re-leased and finished by the other worker; after SIGCONT the
# stopped worker's late result arrives and is dropped (only leased work is
# stored: its lease is gone), and the sweep ends with the fault-free export. (A worker with prefetch
# holds a queued job too: every lease it held is checked the same way.)
#
# A lease past its deadline takes its worker for hung (PROTOCOL.md,
# "Deadlines"): every lease it holds goes back at once, struck like a death
# only if it held that one job (else none is struck and each runs alone
# next), and it gets no new job until it answers; its late results lift that.
#
# Path exercised: the per-job DEADLINE, not heartbeat silence. Master and
# workers run with liveness 60 (x 1 s heartbeat, which is also the ZMTP
# heartbeat timeout), so nobody is declared dead or disconnected during the
# stop (the deadline plus the time the other worker needs); the case checks
# that the only requeue is "lease deadline passed" and that no job got a
# death strike. (Silence and disconnects are exercised by the partition and
# kill cases.)
#
# To be sure the worker really holds a job when stopped: after the stop, a
# job the ledger shows leased to it must reach its deadline (a requeue event)
# instead of being completed by a result that was already on its way; if all
# its results were in flight we resume the worker and try again. The worker
# stopped is one the ledger shows holding a job at that moment: a newcomer's
# results are all verified first (common/verification.h), and a worker that
# falls behind may spend the whole of this short sweep running those checks,
# whose leases are the board's and not the ledger's.
source "$(dirname "$0")/lib.sh"
use_reference
total=$(stat "$REF_DB" evaluations)
db=$TMP/hung.db
deadline=$((5 * ${ERCS_FAULTS_TIME_SCALE:-1}))
PORT=$(free_port)
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "tcp://127.0.0.1:$PORT" \
  --job-deadline "$deadline" --liveness 60 >"$TMP/master.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
wait_until 30 "the master to listen" grep -qF "listening on" "$TMP/master.log"
workers=()
for i in 1 2; do
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --liveness 60 >"$TMP/worker$i.log" 2>&1 &
  workers+=($!)
  PIDS+=($!)
done
wait_until 60 "the first results" evaluations_at_least "$db" 4
victim=
name=

# held_jobs: "JOB ATTEMPT" per lease the ledger shows the victim holding (a
# worker may hold more than one: a running job and prefetched ones)
held_jobs() { sql "$db" "SELECT id, attempts FROM jobs WHERE state = 1 AND lease_worker = '$name'" | tr '|' ' '; }
# outcome JOB ATTEMPT: "deadline" once that lease was released at its
# deadline, "done" if the lease's own result was committed, else nothing
outcome() {
  sql "$db" "SELECT CASE
      WHEN EXISTS (SELECT 1 FROM evaluations WHERE job_id = $1 AND attempt = $2) THEN 'done'
      WHEN EXISTS (SELECT 1 FROM events WHERE job_id = $1 AND kind = 'requeue') THEN 'deadline'
      ELSE '' END"
}
all_resolved() {
  local j a
  for lease in "${held[@]}"; do
    read -r j a <<<"$lease"
    [ -n "$(outcome "$j" "$a")" ] || return 1
  done
}
# stuck: the victim's leases that passed their deadline ("JOB ATTEMPT" each)
stuck=()
# leaseholder: the pid of a worker the ledger shows holding a job, if any
leaseholder() {
  local w
  for w in "${workers[@]}"; do
    [ -n "$(sql "$db" "SELECT 1 FROM jobs WHERE state = 1 AND lease_worker = '$(worker_name "$w")' LIMIT 1")" ] &&
      { echo "$w"; return 0; }
  done
  return 0
}
for try in $(seq 1 20); do
  victim=$(leaseholder)
  if [ -z "$victim" ]; then
    sleep 0.1
    continue
  fi
  name=$(worker_name "$victim")
  kill -STOP "$victim"
  mapfile -t held < <(held_jobs)
  if [ "${#held[@]}" -gt 0 ]; then
    wait_until $((deadline + 30)) "the stopped worker's leases to be resolved" all_resolved
    for lease in "${held[@]}"; do
      [ "$(outcome $lease)" = deadline ] && stuck+=("$lease")
    done
    [ "${#stuck[@]}" -gt 0 ] && break
    echo "try $try: the results of ${held[*]} were already on their way; resuming and trying again"
  fi
  kill -CONT "$victim"
  sleep "0.$((RANDOM % 5))"
done
[ "${#stuck[@]}" -gt 0 ] || fail "could not stop the worker while it held a job in 20 tries"
echo "stopped $name holding ${#stuck[@]} lease(s) (job attempt: ${stuck[*]}) that passed the deadline"

# the jobs are re-leased and finished elsewhere while the victim is stopped
for lease in "${stuck[@]}"; do
  read -r job attempt <<<"$lease"
  wait_until 60 "job $job to be finished by the other worker" \
    eval "[ \"\$(sql '$db' 'SELECT attempt > $attempt FROM evaluations WHERE job_id = $job')\" = 1 ]"
done
kill -0 "$victim" || fail "the stopped worker died"
[ "$(stat "$db" duplicates)" -eq 0 ] || fail "a duplicate before the stopped worker resumed"
kill -CONT "$victim"
late_dropped() {
  local j a
  for lease in "${stuck[@]}"; do
    read -r j a <<<"$lease"
    grep -qF "result for job $j attempt $a it does not hold; dropped" "$TMP/master.log" || return 1
  done
}
wait_until 60 "the late results to be dropped" late_dropped

wait_exit "$MASTER" 120
[ "$RC" -eq 0 ] || fail "master exited with $RC"
for w in "${workers[@]}"; do
  wait_exit "$w" 30
  [ "$RC" -eq 0 ] || fail "worker $w exited with $RC (expected 0 after the master's bye)"
done

finish_against_reference "$db"
# each late result was dropped, never stored: no duplicate, no row of it;
# the deadline path and nothing else: one requeue per stuck lease
[ "$(stat "$db" duplicates)" -eq 0 ] || fail "$(stat "$db" duplicates) duplicates stored, expected none"
for lease in "${stuck[@]}"; do
  read -r job attempt <<<"$lease"
  [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE job_id = $job AND attempt = $attempt")" -eq 0 ] ||
    fail "the late result of job $job attempt $attempt was stored"
  [ "$(sql "$db" "SELECT count(*) FROM events WHERE kind = 'requeue' AND job_id = $job
        AND detail LIKE 'lease deadline passed%'")" -eq 1 ] || fail "job $job was not requeued at its deadline"
done
# the first lease to expire is logged; the others go back with it (the
# first may be a verification lease, which `stuck` does not show)
grep -qE "lease of job [0-9]+ attempt [0-9]+ on $name passed its deadline" "$TMP/master.log" ||
  fail "the master did not log the deadline of any lease of $name"
[ "$(stat "$db" requeued)" -eq "${#stuck[@]}" ] ||
  fail "other requeues: $(sql "$db" "SELECT job_id || ':' || detail FROM events WHERE kind = 'requeue'")"
# a strike only if the stopped worker held that job alone: the leases it
# held are the drain line's count (verification leases are the board's, not
# the ledger's, so `stuck` may not show them all)
released=$(grep -oE "worker $name let a lease pass its deadline \([0-9]+ lease" "$TMP/master.log" | head -1 |
  grep -oE "[0-9]+ lease" | grep -oE "^[0-9]+")
[ -n "$released" ] || fail "no drain line with a lease count for $name"
if [ "${#stuck[@]}" -gt 1 ] || [ "$released" -gt 1 ]; then
  [ "$(sql "$db" "SELECT count(*) FROM jobs WHERE deaths > 0")" -eq 0 ] ||
    fail "a job got a strike though the stopped worker held $released lease(s)"
else
  read -r job attempt <<<"${stuck[0]}"
  [ "$(sql "$db" "SELECT count(*) FROM jobs WHERE deaths > 0 AND id != $job")" -eq 0 ] || fail "another job got a strike"
  [ "$(sql "$db" "SELECT deaths FROM jobs WHERE id = $job")" -eq 1 ] || fail "job $job, held alone, was not struck once"
fi
[ "$(stat "$db" workers_drained)" -ge 1 ] || fail "the stopped worker was not drained"
grep -qF "worker $name let a lease pass its deadline" "$TMP/master.log" || fail "no drain line for $name"
if grep -E "silent for|unreachable" "$TMP/master.log"; then fail "a worker was declared dead or gone"; fi
[ "$(stat "$db" evaluations)" -eq "$total" ] || fail "evaluation count differs from the fault-free run"
echo "ok: ${#stuck[@]} lease(s) re-leased at the ${deadline} s deadline, finished elsewhere, each late result dropped, never stored"
