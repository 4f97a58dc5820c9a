#!/usr/bin/env bash
# No usable worker (issue 33): the only worker is a liar (fitness 1e300 for
# every job), barred after two bad results. The master says within 10 s (and
# the wait's slack) that workers are connected but none is usable, and why
# ("1 barred (last for: ...)"); the progress line says "0 usable worker(s) of
# 1 connected (1 barred)"; `stats --json` counts the barring and the
# connection. Then an
# honest worker joins, the sweep finishes and the export equals the
# fault-free one.
source "$(dirname "$0")/lib.sh"
use_reference
db=$TMP/nobody.db
start_sweep "$db" 0
"$BIN/ercs-rogue-worker" --fingerprint "$("$BIN/ercs-worker" fingerprint)" --connect "tcp://127.0.0.1:$PORT" \
  --mode lie --fitness 1e300 --capacity 2 --seconds 300 >"$TMP/liar.log" 2>&1 &
PIDS+=("$!")
said() { grep -q "no usable worker for [0-9]* s: 1 connected, 1 barred (last for: .*fitness" "$TMP/master.log"; }
wait_until 30 "the master to say no worker is usable" said
grep "no usable worker" "$TMP/master.log" | head -1
[ "$(stat "$db" workers_barred)" -eq 1 ] || fail "stats counts $(stat "$db" workers_barred) barred workers, expected 1"
# the progress line and stats count the connections (issue 33 item 2)
progress() { grep -q "0 usable worker(s) of 1 connected (1 barred)" "$TMP/master.log"; }
wait_until 10 "the progress line to count the barred worker" progress
[ "$(stat "$db" workers_connected)" -eq 1 ] || fail "stats counts $(stat "$db" workers_connected) connected workers, expected 1"
"$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" >"$TMP/honest.log" 2>&1 &
PIDS+=("$!")
wait_exit "$MASTER" 300
[ "$RC" -eq 0 ] || fail "master exited with $RC"
finish_against_reference "$db"
echo "ok: the master said no worker was usable and why; an honest worker then finished the sweep; export identical"
