#!/usr/bin/env bash
# Clone: a peer says Hello with an honest worker's host and pid (and the real
# fingerprint) and answers every job at once with a plausible wrong number
# (fitness 0.5, inside every task's range). A worker's identity is its
# connection, not what it claims (issue 29): the clone is a second worker,
# named host:pid#2, verified as a newcomer, caught and quarantined alone;
# nobody honest is quarantined, every result of the clone is run again and
# what was bred from it bred again, and the export equals the fault-free
# one. With 2 and with 3 honest workers (the master's own local workers).
source "$(dirname "$0")/lib.sh"
use_reference
fingerprint=$("$BIN/ercs-worker" fingerprint)

joined() { [ "$(grep -c "worker .* joined" "$TMP/master.log")" -ge "$1" ]; }

for honest in 2 3; do
  db=$TMP/clone$honest.db
  : >"$TMP/master.log"
  start_sweep "$db" "$honest"
  wait_until 60 "$honest local workers to join" joined "$honest"
  victim=$(worker_pids | head -1)
  [ -n "$victim" ] || fail "no local worker to clone"
  "$BIN/ercs-rogue-worker" --fingerprint "$fingerprint" --connect "tcp://127.0.0.1:$PORT" --mode lie --fitness 0.5 \
    --capacity 2 --host "$(hostname)" --pid "$victim" --seconds 300 >"$TMP/clone$honest.log" 2>&1 &
  CLONE=$!
  PIDS+=("$CLONE")
  wait_exit "$MASTER" 300
  [ "$RC" -eq 0 ] || fail "$honest honest: master exited with $RC"
  kill "$CLONE" 2>/dev/null || true
  wait_exit "$CLONE" 10
  cat "$TMP/clone$honest.log"
  answered=$(grep -o "[0-9]* answered" "$TMP/clone$honest.log" | grep -o "^[0-9]*")
  [ "${answered:-0}" -ge 1 ] || fail "$honest honest: the clone answered no job: the case tests nothing"

  name=$(worker_name "$victim")
  quarantined=$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")
  [ "$quarantined" = "$name#2" ] || fail "$honest honest: quarantined '$quarantined', the clone is $name#2"
  [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$name#2'")" -eq 0 ] ||
    fail "$honest honest: results of the clone are still stored"
  [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$name'")" -ge 1 ] ||
    fail "$honest honest: the cloned worker $name has no result stored"
  [ "$(stat "$db" quarantined)" -eq 0 ] || fail "$honest honest: a job was quarantined"
  finish_against_reference "$db"
  echo "ok: $honest honest: the clone of $name answered $answered job(s), was quarantined as $name#2 alone;" \
    "$(stat "$db" results_corrected) result(s) corrected, $(stat "$db" rebred_generations) generation(s) bred again; export identical"
done
