#!/usr/bin/env bash
# Sprayer and replayer: only leased work is stored (issue 29). Beside one
# honest worker, a peer sends valid-looking Results (fitness 1, a level run's
# step count) for job ids 1..64, attempts 1..3, at 2,000 per second for the
# whole sweep: first without ever saying Hello (spray), then as an admitted
# worker that was never leased anything (replay: Hello, Ready(0)). Every such
# result is dropped before the board sees it: no row of it is stored, the
# export equals the fault-free one, the master exits 0, the log stays small
# (rate-limited lines, not one per message: before, 30 MB in 19 s) and the
# ledger no larger than the fault-free one's, and the master says once how
# many it dropped.
source "$(dirname "$0")/lib.sh"
use_reference
ref_events=$(sql "$REF_DB" "SELECT count(*) FROM events")

for mode in spray replay; do
  db=$TMP/$mode.db
  : >"$TMP/master.log"
  start_sweep "$db" 1
  "$BIN/ercs-rogue-worker" --fingerprint "$("$BIN/ercs-worker" fingerprint)" --connect "tcp://127.0.0.1:$PORT" \
    --mode "$mode" --rate 2000 --jobs 64 --seconds 300 >"$TMP/$mode.log" 2>&1 &
  ROGUE=$!
  PIDS+=("$ROGUE")
  wait_exit "$MASTER" 300
  [ "$RC" -eq 0 ] || fail "$mode: master exited with $RC"
  kill "$ROGUE" 2>/dev/null || true
  wait_exit "$ROGUE" 10
  cat "$TMP/$mode.log"
  sprayed=$(grep -o "[0-9]* sprayed" "$TMP/$mode.log" | grep -o "^[0-9]*")
  [ "${sprayed:-0}" -ge 2000 ] || fail "$mode: the peer sent ${sprayed:-0} result(s): the case tests nothing"

  finish_against_reference "$db"
  [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker NOT LIKE '$(hostname):%' OR worker LIKE '%#%'")" -eq 0 ] ||
    fail "$mode: a result from the rogue peer was stored"
  [ "$(sql "$db" "SELECT count(*) FROM events")" -le "$ref_events" ] ||
    fail "$mode: $(sql "$db" "SELECT count(*) FROM events") event rows against $ref_events fault-free"
  log_bytes=$(wc -c <"$TMP/master.log")
  [ "$log_bytes" -le 100000 ] || fail "$mode: the master log grew to $log_bytes bytes"
  db_bytes=$(cat "$db" "$db-wal" 2>/dev/null | wc -c)
  ref_bytes=$(cat "$REF_DB" "$REF_DB-wal" 2>/dev/null | wc -c)
  [ "$db_bytes" -le $((ref_bytes * 2)) ] || fail "$mode: the ledger is $db_bytes bytes against $ref_bytes fault-free"
  line=$(grep -o "dropped [0-9]* result(s) never leased to their sender: [0-9]* from admitted workers for jobs they did not hold, [0-9]* from peers that never said hello" "$TMP/master.log") ||
    fail "$mode: no line counting the dropped results"
  dropped=$(echo "$line" | grep -o "^dropped [0-9]*" | grep -o "[0-9]*$")
  # most of what was sent (the rest arrived after the master stopped listening)
  [ "$dropped" -ge $((sprayed / 2)) ] || fail "$mode: $dropped dropped of $sprayed sent"
  if [ "$mode" = spray ]; then
    echo "$line" | grep -q " 0 from admitted workers" || fail "spray: counted as from an admitted worker: $line"
  else
    echo "$line" | grep -q " 0 from peers that never said hello" || fail "replay: counted as from an unknown peer: $line"
  fi
  echo "ok: $mode: $sprayed result(s) sent, $dropped dropped, none stored; log $log_bytes bytes; export identical"
done
