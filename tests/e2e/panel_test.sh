#!/usr/bin/env bash
# ercs-master panel (issue 15): the champions of a finished sweep on held-out
# scenarios. Killed mid-way (kill -9) and run again, it completes with no
# evaluation twice and the same results as an uninterrupted panel with
# another worker count; a database without a finished experiment is refused
# (exit 2) and so is a missing one.
SWEEP=${ERCS_SOURCE_DIR:?}/tests/e2e/robust.toml
source "$(dirname "$0")/lib.sh"

run_sweep "$TMP/sweep.db" 2 || fail "sweep failed"
trained=$(stat "$TMP/sweep.db" evaluations)
cp "$TMP/sweep.db" "$TMP/ref.db"
cp "$TMP/sweep.db" "$TMP/crash.db"
panel() {  # DB WORKERS
  "$BIN/ercs-master" panel --db "$1" --scenarios 30 --tasks all --local-workers "$2" \
    --bind "tcp://127.0.0.1:$(free_port)" >>"$TMP/panel.log" 2>&1
}
panel "$TMP/ref.db" 1 || fail "panel failed"
"$BIN/ercs-query" --db "$TMP/ref.db" --json robustness >"$TMP/ref.json"
# 4 champions x 2 tasks x (30 scenarios + the nominal)
jobs=$(sqlite3 -readonly "$TMP/ref.db" 'SELECT COUNT(*) FROM jobs WHERE panel_id > 0 AND state = 2')
[ "$jobs" -eq 248 ] || fail "panel has $jobs done jobs, expected 248"
# the panel's worker is recorded under the sweep (the dashboard's workers), gone when the panel ends
before=$(sqlite3 -readonly "$TMP/sweep.db" 'SELECT COUNT(*) FROM workers')
panel_workers=$(sqlite3 -readonly "$TMP/ref.db" "SELECT COUNT(*), MIN(own), MIN(results), SUM(left_at IS NULL) FROM workers WHERE worker NOT IN (SELECT worker FROM workers WHERE rowid <= $before)")
[ "$panel_workers" = "1|1|248|0" ] || fail "the panel's workers as recorded (count|own|results|still open): $panel_workers"
rows=$(python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(len(d["rows"]), d["finished"], d["rows"][0]["scenarios"])' "$TMP/ref.json")
[ "$rows" = "8 True 30" ] || fail "robustness rows: $rows"
# held-out: no panel draw is a training draw
sqlite3 -readonly "$TMP/ref.db" 'SELECT COUNT(*) FROM jobs WHERE panel_id > 0 AND draw <> -2' | grep -qx 0 ||
  fail "a panel job carries a training draw"

PORT=$(free_port)
"$BIN/ercs-master" panel --db "$TMP/crash.db" --scenarios 30 --tasks all --local-workers 2 \
  --bind "tcp://127.0.0.1:$PORT" >>"$TMP/panel.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
wait_for_evaluations "$TMP/crash.db" $((trained + 60))
kill -9 "$MASTER"; wait "$MASTER" 2>/dev/null || true
done_before=$(sqlite3 -readonly "$TMP/crash.db" 'SELECT COUNT(*) FROM jobs WHERE panel_id > 0 AND state = 2')
[ "$done_before" -lt 248 ] || fail "the panel finished before it was killed; nothing tested"
sleep 0.5
panel "$TMP/crash.db" 2 || fail "resumed panel failed"
"$BIN/ercs-query" --db "$TMP/crash.db" --json robustness >"$TMP/crash.json"
cmp "$TMP/ref.json" "$TMP/crash.json" || fail "panel results differ after kill -9 and rerun"
[ "$(stat "$TMP/crash.db" evaluations)" -eq $((trained + 248)) ] || fail "an evaluation is missing or ran twice"
[ "$(stat "$TMP/crash.db" duplicates)" -eq 0 ] || fail "a committed panel job was evaluated again"
# a third run finds everything done and evaluates nothing
panel "$TMP/crash.db" 1 || fail "third panel run failed"
[ "$(stat "$TMP/crash.db" evaluations)" -eq $((trained + 248)) ] || fail "a finished panel evaluated again"

# Refusals: exit 2, said plainly.
set +e
"$BIN/ercs-master" panel --db "$TMP/missing.db" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "missing database: exit $rc"
[ ! -e "$TMP/missing.db" ] || fail "panel created a database"
# a sweep stopped before any experiment finished (no workers)
"$BIN/ercs-master" run --sweep "$SRC/tests/e2e/tiny.toml" --db "$TMP/empty.db" \
  --bind "tcp://127.0.0.1:$(free_port)" >"$TMP/empty.log" 2>&1 &
MASTER=$!
PIDS+=("$MASTER")
for _ in $(seq 1 100); do grep -q "listening" "$TMP/empty.log" && break; sleep 0.1; done
kill -TERM "$MASTER"; wait "$MASTER" 2>/dev/null || true
[ -e "$TMP/empty.db" ] || fail "the unfinished sweep left no database"
set +e
"$BIN/ercs-master" panel --db "$TMP/empty.db" --perturbation "$SWEEP" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -eq 2 ] || fail "no finished experiment: exit $rc"
grep -q "no finished experiment" "$TMP/err.log" || fail "no clear message: $(cat "$TMP/err.log")"
echo "ok: panel of 248 evaluations, killed after $done_before, rerun: same results, none twice"
