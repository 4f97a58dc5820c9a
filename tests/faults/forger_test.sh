#!/usr/bin/env bash
# Forger: a peer with the real fingerprint answers jobs with a plausible
# wrong number (fitness 0.5) and, every 3 answers, drops its connection and
# comes back as a new worker claiming the next pid, so that no record ever
# follows it. Trust is earned per connection (issue 29): each new identity
# is a newcomer whose results are all verified, so each one that answered
# is caught; every result it stored runs again and the export equals the
# fault-free one; the master exits 0 and nobody honest is quarantined.
source "$(dirname "$0")/lib.sh"
use_reference
db=$TMP/forger.db
start_sweep "$db" 2
"$BIN/ercs-rogue-worker" --fingerprint "$("$BIN/ercs-worker" fingerprint)" --connect "tcp://127.0.0.1:$PORT" \
  --mode lie --fitness 0.5 --capacity 2 --rejoin-after 3 --seconds 300 >"$TMP/forger.log" 2>&1 &
FORGER=$!
PIDS+=("$FORGER")
wait_exit "$MASTER" 300
[ "$RC" -eq 0 ] || fail "master exited with $RC"
kill "$FORGER" 2>/dev/null || true
wait_exit "$FORGER" 10
cat "$TMP/forger.log"
rejoins=$(grep -o "[0-9]* rejoin(s)" "$TMP/forger.log" | grep -o "^[0-9]*")
[ "${rejoins:-0}" -ge 2 ] || fail "the forger changed identity ${rejoins:-0} time(s): the case tests nothing"

finish_against_reference "$db"
[ "$(sql "$db" "SELECT count(*) FROM quarantined_workers WHERE worker NOT LIKE 'rogue:%'")" -eq 0 ] ||
  fail "an honest worker was quarantined: $(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")"
[ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker LIKE 'rogue:%'")" -eq 0 ] ||
  fail "results of the forger are still stored"
caught=$(sql "$db" "SELECT count(*) FROM quarantined_workers")
[ "$caught" -ge 2 ] || fail "$caught identity(ies) of the forger quarantined, expected one per identity that answered (>= 2)"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "a job was quarantined"
echo "ok: the forger took $((rejoins + 1)) identities; $caught quarantined, $(stat "$db" results_corrected) result(s)" \
  "corrected; export identical"
