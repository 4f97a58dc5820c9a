#!/usr/bin/env bash
# Bred from a liar: a worker that scores every job at 0.9 of the truth
# (--fault-scale-fitness 0.9) works alone first, so that generations are bred
# from its numbers before anyone can check them; then two honest workers
# join. It is quarantined, every result it stored runs again, and the
# generations bred from its numbers are deleted and bred again from the
# corrected ones: the export equals the fault-free run, and the ledger's
# rebreeds say what was redone.
source "$(dirname "$0")/lib.sh"
use_reference

db=$TMP/bred.db
start_sweep "$db" 0
"$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --enable-test-faults --fault-scale-fitness 0.9 \
  >"$TMP/liar.log" 2>&1 &
LIAR=$!
PIDS+=("$LIAR")
liar=$(worker_name "$LIAR")
# past generation 0 of the experiments: later generations are bred from it
bred_from_liar() { [ "$(sql "$db" "SELECT count(*) FROM generations WHERE generation >= 1" 2>/dev/null || echo 0)" -ge 2 ]; }
wait_until 120 "generations bred from the liar's results" bred_from_liar
for i in 1 2; do
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" >"$TMP/honest$i.log" 2>&1 &
  PIDS+=("$!")
done
wait_exit "$MASTER" 300
[ "$RC" -eq 0 ] || fail "master exited with $RC"
kill "$LIAR" 2>/dev/null || true

finish_against_reference "$db"
[ "$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")" = "$liar" ] || fail "the liar $liar was not quarantined"
[ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$liar'")" -eq 0 ] || fail "results of the liar are still stored"
rebred=$(stat "$db" rebred_generations)
[ "$rebred" -ge 1 ] || fail "no generation was bred again: the case tests nothing"
grep -q "bred again" "$TMP/master.log" || fail "no rebreed line in the log"
echo "ok: liar $liar quarantined; $(stat "$db" rebreeds) rewind(s), $rebred generation(s) bred again," \
  "$(stat "$db" discarded_evaluations) evaluation(s) discarded; export identical"
