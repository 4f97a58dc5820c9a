#!/usr/bin/env bash
# kill -9 of workers mid-job: the launcher restarts them, the jobs are
# requeued, and the sweep finishes with the same export as a fault-free run.
source "$(dirname "$0")/lib.sh"
reference_export
total=$(stat "$TMP/reference.db" evaluations)
start_sweep "$TMP/faulty.db" 2
master=$MASTER
kills=0
for target in 4 10 16; do
  [ "$target" -lt "$total" ] || break
  wait_for_evaluations "$TMP/faulty.db" "$target"
  victim=$(worker_pids | head -1)
  [ -n "$victim" ] && kill -9 "$victim" && kills=$((kills + 1))
done
wait "$master" || fail "master exited with $?"
[ "$kills" -ge 2 ] || fail "only $kills workers were killed"
export_csv "$TMP/faulty.db" >"$TMP/faulty.csv"
cmp "$TMP/reference.csv" "$TMP/faulty.csv" || fail "export differs after worker kills"
[ "$(stat "$TMP/faulty.db" requeued)" -ge 1 ] || fail "no job was requeued after $kills kills"
[ "$(stat "$TMP/faulty.db" quarantined)" -eq 0 ] || fail "a job was quarantined"
echo "ok: $kills workers killed, $(stat "$TMP/faulty.db" requeued) jobs requeued, same export"
