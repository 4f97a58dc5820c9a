#!/usr/bin/env bash
# kill -9 of the master mid-sweep: its workers die with it; `run` again
# resumes and finishes with the same export, never re-running a committed job.
source "$(dirname "$0")/lib.sh"
reference_export
total=$(stat "$TMP/reference.db" evaluations)
start_sweep "$TMP/crash.db" 2
master=$MASTER
wait_for_evaluations "$TMP/crash.db" $((total / 3))
workers=$(worker_pids | tr '\n' ' ')
kill -9 "$master"; wait "$master" 2>/dev/null || true
committed=$(stat "$TMP/crash.db" evaluations)
# Local workers exit with their master (PR_SET_PDEATHSIG), even after kill -9.
for _ in $(seq 1 50); do
  alive=0
  for w in $workers; do kill -0 "$w" 2>/dev/null && alive=1; done
  [ $alive -eq 0 ] && break
  sleep 0.1
done
[ $alive -eq 0 ] || fail "workers $workers outlived their master"
run_sweep "$TMP/crash.db" 2 || fail "resumed run failed"
export_csv "$TMP/crash.db" >"$TMP/crash.csv"
cmp "$TMP/reference.csv" "$TMP/crash.csv" || fail "export differs after a master crash"
# Every job is evaluated once: as many accepted results as the fault-free run,
# and no duplicate (a re-run committed job would be one).
[ "$(stat "$TMP/crash.db" evaluations)" -eq "$total" ] || fail "evaluation count differs"
[ "$(stat "$TMP/crash.db" duplicates)" -eq 0 ] || fail "a committed job was evaluated again"
grep -q "resuming" "$TMP/master.log" || fail "second run did not resume"
echo "ok: killed after $committed of $total results, resumed, same export"
