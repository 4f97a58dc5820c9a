#!/usr/bin/env bash
# Churn: 50 peers with the real fingerprint say Hello, take a job each, hold
# it for a random 0-2 s and vanish without a word, then come back as new
# workers with new pids, for the whole sweep, beside the master's 2 own
# workers. A lost lease of a worker with no record is no evidence against
# its job (issue 29): no job is struck or quarantined. Connections with no
# record share a bounded number of leases (master/lease_planner.h), served
# after established workers, so the sweep takes at most twice the
# fault-free run's wall time measured here (plus one hold: the last job a
# churner took), and the export equals the fault-free one. The storm sweep
# (about 0.4 s a job, some 30 s on 2 workers): each generation can wait for
# one churned job (a hold and its detection), a fixed cost that would
# dominate a sweep of a few seconds.
# CHURN_SWEEP: another sweep file (tests/bench/churn_bench.sh: a 60-s churn).
FAULTS_SWEEP=${CHURN_SWEEP:-$(dirname "$0")/storm.toml}
source "$(dirname "$0")/lib.sh"
use_reference

started=$(date +%s%N)
run_sweep "$TMP/alone.db" 2 || fail "the fault-free sweep failed"
alone_ms=$((($(date +%s%N) - started) / 1000000))

db=$TMP/churn.db
: >"$TMP/master.log"
started=$(date +%s%N)
start_sweep "$db" 2
"$BIN/ercs-rogue-worker" --fingerprint "$("$BIN/ercs-worker" fingerprint)" --connect "tcp://127.0.0.1:$PORT" \
  --mode churn --peers 50 --hold-ms 2000 --seconds 300 >"$TMP/churn.log" 2>&1 &
CHURN=$!
PIDS+=("$CHURN")
wait_exit "$MASTER" 300
[ "$RC" -eq 0 ] || fail "master exited with $RC"
churn_ms=$((($(date +%s%N) - started) / 1000000))
kill "$CHURN" 2>/dev/null || true
wait_exit "$CHURN" 10
cat "$TMP/churn.log"
taken=$(grep -o "[0-9]* job(s) received" "$TMP/churn.log" | grep -o "^[0-9]*")
rejoins=$(grep -o "[0-9]* rejoin(s)" "$TMP/churn.log" | grep -o "^[0-9]*")
[ "${taken:-0}" -ge 10 ] || fail "the churners took ${taken:-0} job(s): the case tests nothing"

finish_against_reference "$db"
[ "$(stat "$db" quarantined)" -eq 0 ] || fail "churn quarantined $(stat "$db" quarantined) job(s)"
[ "$(sql "$db" "SELECT count(*) FROM jobs WHERE deaths > 0")" -eq 0 ] || fail "churn struck a job"
[ "$(stat "$db" requeued)" -ge 10 ] || fail "$(stat "$db" requeued) requeues: the lost leases did not come back"
[ "$churn_ms" -le $((2 * alone_ms + 2000 * ${ERCS_FAULTS_TIME_SCALE:-1})) ] ||
  fail "churn slowed the sweep from ${alone_ms} ms to ${churn_ms} ms (allowed: twice, plus one 2 s hold)"
echo "ok: 50 churning peers took $taken job(s) over $((rejoins + 50)) connection(s); no job struck or quarantined;" \
  "${churn_ms} ms against ${alone_ms} ms fault-free; export identical"
