#!/usr/bin/env bash
# A sweep whose verification policy cannot be met exits 4: two workers start
# it, one is killed for good after the first results, and the checks the
# survivor's later results ask for have nobody to run them (every worker left
# has run them), so they end `unverified`. The export is still the
# fault-free one (a check changes nothing unless results differ); the last
# line says how many are left and how to accept them; a finished sweep run
# again gives the same exit, and --allow-unverified makes it 0. With one
# worker from the start nobody can check, which is a warning, not an exit
# code (the reference run, exit 0).
source "$(dirname "$0")/lib.sh"
use_reference
db=$TMP/unverified.db
PORT=$(free_port)
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "tcp://127.0.0.1:$PORT" --liveness 3 \
  >"$TMP/master.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
wait_until 30 "the master to listen" grep -qF "listening on" "$TMP/master.log"
workers=()
for i in 1 2; do
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --liveness 3 >"$TMP/worker$i.log" 2>&1 &
  workers+=($!)
  PIDS+=($!)
done
wait_until 60 "results from both workers" eval \
  "[ \"\$(sql '$db' 'SELECT COUNT(DISTINCT worker) FROM evaluations')\" = 2 ]"
kill -9 "${workers[1]}"
wait_exit "$MASTER" 180
[ "$RC" -eq 4 ] || fail "master exited with $RC, expected 4 (results left unverified)"
grep -qE "finished with [1-9][0-9]* result\(s\) the verification policy asked to check left unverified" \
  "$TMP/master.log" || fail "no summary line of the unverified results"
grep -qF -- "--allow-unverified for 0" "$TMP/master.log" || fail "the summary does not say how to accept them"
[ "$(stat "$db" unverified)" -gt 0 ] || fail "stats --json counts no unverified result"
[ "$(stat "$db" result_workers)" -eq 2 ] || fail "stats --json: expected results from 2 workers"
finish_against_reference "$db"
# the finished sweep, run again: the same verdict, or 0 when accepted
rc=0
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "tcp://127.0.0.1:$(free_port)" >"$TMP/again.log" 2>&1 || rc=$?
[ "$rc" -eq 4 ] || fail "the finished sweep run again exited $rc, expected 4"
rc=0
"$BIN/ercs-master" run --sweep "$SWEEP" --db "$db" --bind "tcp://127.0.0.1:$(free_port)" --allow-unverified \
  >"$TMP/accepted.log" 2>&1 || rc=$?
[ "$rc" -eq 0 ] || fail "--allow-unverified: exit $rc, expected 0"
# one worker from the start: a warning and exit 0 (the reference run, whose
# log is beside its database)
ref_log=${REF_DB%.db}.log
if [ -f "$ref_log" ] && [ "$(stat "$REF_DB" unverified)" -gt 0 ]; then
  grep -qE "result\(s\) unverified: one worker ran this sweep" "$ref_log" ||
    fail "the one-worker reference has unverified results but no warning in $ref_log"
fi
echo "ok: $(stat "$db" unverified) result(s) left unverified after a worker was lost: exit 4; accepted: exit 0"
