#!/usr/bin/env bash
# A rare liar: one worker of three multiplies the fitness of 1 job in 25 by
# 0.99 (ercs-worker serve --fault-scale-fitness 0.99 --fault-lie-one-in 25),
# plausible numbers that no range check can catch. Sampling alone at the
# default fraction 0.02 missed it; a new worker's first 100 results are now
# all verified, so it is caught with probability 1 - (24/25)^100 = 0.983 per
# run. When it is caught, every result it stored runs again, the
# generations bred from a corrected result are bred again, and the export
# equals the fault-free one.
#
# RUNS seeded runs (ERCS_LIAR_RUNS, 3 here; tests/bench/liar_detection_bench.sh
# runs 10): every run exits 0, every run that quarantines the liar exports
# exactly the fault-free run, and at most one run in three may miss it.
source "$(dirname "$0")/lib.sh"
SWEEP=$FAULTS_DIR/rare_liar.toml
make_reference "$TMP" 1
REF_CSV=$TMP/rare_liar.csv
RUNS=${ERCS_LIAR_RUNS:-3}

caught=0
rebred=0
for seed in $(seq 1 "$RUNS"); do
  db=$TMP/liar$seed.db
  : >"$TMP/master.log"
  start_sweep "$db" 0
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --enable-test-faults --fault-scale-fitness 0.99 \
    --fault-lie-one-in 25 --fault-lie-seed "$seed" >"$TMP/liar$seed.log" 2>&1 &
  LIAR=$!
  PIDS+=("$LIAR")
  for i in 1 2; do
    "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" >"$TMP/honest$seed-$i.log" 2>&1 &
    PIDS+=("$!")
  done
  wait_exit "$MASTER" 300
  [ "$RC" -eq 0 ] || fail "seed $seed: master exited with $RC"
  liar=$(worker_name "$LIAR")
  quarantined=$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")
  if [ -n "$quarantined" ]; then
    [ "$quarantined" = "$liar" ] || fail "seed $seed: quarantined '$quarantined', the liar is $liar"
    [ "$(sql "$db" "SELECT count(*) FROM evaluations WHERE worker = '$liar'")" -eq 0 ] ||
      fail "seed $seed: results of the liar are still stored"
    integrity_ok "$db"
    export_csv "$db" >"$TMP/final.csv"
    cmp "$REF_CSV" "$TMP/final.csv" || {
      diff "$REF_CSV" "$TMP/final.csv" | head -10
      fail "seed $seed: the liar was caught but the export differs from the fault-free run"
    }
    caught=$((caught + 1))
    n=$(stat "$db" rebred_generations)
    rebred=$((rebred + n))
    echo "seed $seed: liar $liar caught; $(stat "$db" results_corrected) result(s) corrected," \
      "$n generation(s) bred again, $(stat "$db" verified) result(s) verified; export identical"
  else
    echo "seed $seed: liar $liar not caught ($(stat "$db" verified) result(s) verified)"
  fi
  kill "$LIAR" 2>/dev/null || true
done
echo "caught in $caught of $RUNS runs; $rebred generation(s) bred again in all"
[ $((caught * 3)) -ge $((RUNS * 2)) ] || fail "the liar was caught in only $caught of $RUNS runs"
[ "$RUNS" -lt 10 ] || [ "$caught" -ge 9 ] || fail "caught in $caught of 10 runs, the target is 9"
