#!/usr/bin/env bash
# Liars at two rates (issue 29): one worker of three multiplies the fitness
# of 1 job in 5 (a share of 0.2) or 1 in 50 (0.02) by 0.99, plausible
# numbers no range check catches. A new worker's first 100 results are all
# verified: at 0.2 it lies in about 34 of its first ~170 results and is
# caught in every run; at 0.02 in about 3.4, so a run misses it with
# probability about 0.98^100 = 0.13 (for the results it sends). Whenever it
# is caught, the export equals the fault-free one; at 0.02 at least one of
# up to three seeded runs must catch it.
source "$(dirname "$0")/lib.sh"
SWEEP=$FAULTS_DIR/rare_liar.toml
make_reference "$TMP" 1
REF_CSV=$TMP/rare_liar.csv

# run ONE_IN SEED: sets CAUGHT (1 or 0); fails if a caught run's export differs
run() {
  local one_in=$1 seed=$2 db=$TMP/liar$1-$2.db
  : >"$TMP/master.log"
  start_sweep "$db" 0
  "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" --enable-test-faults --fault-scale-fitness 0.99 \
    --fault-lie-one-in "$one_in" --fault-lie-seed "$seed" >"$TMP/liar.log" 2>&1 &
  local liar=$!
  PIDS+=("$liar")
  for i in 1 2; do
    "$BIN/ercs-worker" serve --connect "tcp://127.0.0.1:$PORT" >"$TMP/honest$i.log" 2>&1 &
    PIDS+=("$!")
  done
  wait_exit "$MASTER" 300
  [ "$RC" -eq 0 ] || fail "1 in $one_in, seed $seed: master exited with $RC"
  kill "$liar" 2>/dev/null || true
  local name quarantined
  name=$(worker_name "$liar")
  quarantined=$(sql "$db" "SELECT group_concat(worker) FROM quarantined_workers")
  CAUGHT=0
  if [ -n "$quarantined" ]; then
    [ "$quarantined" = "$name" ] || fail "1 in $one_in, seed $seed: quarantined '$quarantined', the liar is $name"
    integrity_ok "$db"
    export_csv "$db" >"$TMP/final.csv"
    cmp "$REF_CSV" "$TMP/final.csv" || fail "1 in $one_in, seed $seed: the liar was caught but the export differs"
    CAUGHT=1
  fi
  echo "1 in $one_in, seed $seed: $([ $CAUGHT -eq 1 ] && echo "caught, export identical" || echo "not caught");" \
    "$(stat "$db" verified) result(s) verified, $(stat "$db" results_corrected) corrected"
}

run 5 1
[ "$CAUGHT" -eq 1 ] || fail "a liar at 0.2 was not caught"
caught=0
for seed in 1 2 3; do
  run 50 "$seed"
  caught=$((caught + CAUGHT))
  [ "$caught" -eq 0 ] || break
done
[ "$caught" -ge 1 ] || fail "a liar at 0.02 was caught in none of 3 runs"
echo "ok: a liar at 0.2 and at 0.02 caught; each caught run's export identical"
