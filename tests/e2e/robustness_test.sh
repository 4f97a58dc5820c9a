#!/usr/bin/env bash
# Robust training (issue 15): a sweep whose individuals meet 3 perturbed
# scenarios gives the same export with 1 and 2 workers and after a master
# kill -9 and resume, with no evaluation twice; a perturbed evaluation is
# the same bits in any process (eval, replay, the sweep's workers); a sweep
# with [perturbation] but scenarios = 0 exports exactly what the nominal one
# does; bad settings are refused with file, line and field, writing nothing.
SWEEP=${ERCS_SOURCE_DIR:?}/tests/e2e/robust.toml
source "$(dirname "$0")/lib.sh"

reference_export
head -1 "$TMP/reference.csv" | grep -q ',optimizer,scenario_fitness$' || fail "no per-scenario column"
# every row: 3 scenario results
bad=$(tail -n +2 "$TMP/reference.csv" | awk -F, '{ if (split($12, v, ";") != 3) n++ } END { print n + 0 }')
[ "$bad" -eq 0 ] || fail "$bad rows without 3 scenario results"
[ "$(sqlite3 -readonly "$TMP/reference.db" 'SELECT COUNT(*) FROM jobs WHERE scenario < 0')" -eq 0 ] ||
  fail "a robust sweep ran a nominal job"
# elites are evaluated again on each generation's draws: no scenario job
# serves two generations
[ "$(sqlite3 -readonly "$TMP/reference.db" \
  'SELECT COUNT(*) FROM individuals i JOIN jobs j ON j.id = i.job_id WHERE j.draw <> i.generation')" -eq 0 ] ||
  fail "an individual reuses another generation's scenario job"

run_sweep "$TMP/two.db" 2 || fail "two-worker run failed"
export_csv "$TMP/two.db" >"$TMP/two.csv"
cmp "$TMP/reference.csv" "$TMP/two.csv" || fail "exports differ between 1 and 2 workers"

total=$(stat "$TMP/reference.db" evaluations)
start_sweep "$TMP/crash.db" 2
wait_for_evaluations "$TMP/crash.db" $((total / 3))
kill -9 "$MASTER"; wait "$MASTER" 2>/dev/null || true
sleep 0.5
run_sweep "$TMP/crash.db" 2 || fail "resumed run failed"
export_csv "$TMP/crash.db" >"$TMP/crash.csv"
cmp "$TMP/reference.csv" "$TMP/crash.csv" || fail "export differs after a master kill -9 and resume"
[ "$(stat "$TMP/crash.db" evaluations)" -eq "$total" ] || fail "evaluation count differs after resume"
[ "$(stat "$TMP/crash.db" duplicates)" -eq 0 ] || fail "a committed job was evaluated again"

# One perturbed evaluation, three processes: two evals and the sweep's worker.
row=$(sqlite3 -readonly "$TMP/reference.db" \
  "SELECT j.genes_text, v.fitness FROM jobs j JOIN evaluations v ON v.job_id = j.id
   WHERE j.experiment = 0 AND j.draw = 1 AND j.scenario = 2 ORDER BY j.id LIMIT 1")
genes=$(echo "${row%%|*}" | tr ';' ',')
# (python, not sqlite3's printf: SQLite prints at most 16 significant digits)
stored=$(python3 - "$TMP/reference.db" <<'PY'
import sqlite3, sys
db = sqlite3.connect("file:" + sys.argv[1] + "?mode=ro", uri=True)
(f,) = db.execute("""SELECT v.fitness FROM jobs j JOIN evaluations v ON v.job_id = j.id
   WHERE j.experiment = 0 AND j.draw = 1 AND j.scenario = 2 ORDER BY j.id LIMIT 1""").fetchone()
print("%.17g" % f)
PY
)
eval_fitness() {
  "$BIN/ercs-worker" eval --morphology snake-1 --task level --genes "$genes" --sweep "$SWEEP" \
    --experiment 0 --generation 1 --scenario 2 | python3 -c 'import json,sys; print("%.17g" % json.load(sys.stdin)["fitness"])'
}
a=$(eval_fitness); b=$(eval_fitness)
[ "$a" = "$b" ] || fail "the same perturbed evaluation differs between processes: $a vs $b"
[ "$a" = "$stored" ] || fail "eval --scenario gives $a, the sweep's worker stored $stored"
nominal=$("$BIN/ercs-worker" eval --morphology snake-1 --task level --genes "$genes" --sweep "$SWEEP" \
  --experiment 0 --generation 1 --scenario 2 | python3 -c 'import json,sys; d=json.load(sys.stdin)["scenario"]; print(d["kind"], d["draw"]["nominal"])')
[ "$nominal" = "training False" ] || fail "eval does not describe the draw: $nominal"
"$BIN/ercs-worker" replay --db "$TMP/reference.db" --experiment 1 --scenario 1 --out "$TMP/replay" >"$TMP/replay.log" 2>&1 ||
  fail "replay --scenario did not reproduce: $(cat "$TMP/replay.log")"
grep -q "fitness reproduced bit for bit" "$TMP/replay.log" || fail "replay --scenario: $(cat "$TMP/replay.log")"

# scenarios = 0 with perturbation ranges: the nominal sweep's export, byte for byte.
sed -e 's/^name = "robust"/name = "nominal"/' -e 's/^scenarios = 3/scenarios = 0/' "$SWEEP" >"$TMP/k0.toml"
SWEEP="$TMP/k0.toml" run_sweep "$TMP/k0.db" 1 || fail "scenarios = 0 run failed"
SWEEP="$SRC/tests/e2e/tiny.toml" run_sweep "$TMP/tiny.db" 1 || fail "tiny run failed"
cmp <(export_csv "$TMP/k0.db") <(export_csv "$TMP/tiny.db") || fail "scenarios = 0 does not reproduce the nominal export"

# Bad settings: named with file, line and field; no database written.
refused() {  # FILE PATTERN
  set +e
  "$BIN/ercs-master" run --sweep "$1" --db "$TMP/refused.db" 2>"$TMP/err.log"; local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$1: exit $rc, expected 2"
  grep -q "$2" "$TMP/err.log" || fail "$1: error does not say '$2': $(cat "$TMP/err.log")"
  [ ! -e "$TMP/refused.db" ] || fail "$1: a refused run created the database"
}
sed 's/^friction = 0.3/friction = 1.3/' "$SWEEP" >"$TMP/range.toml"
refused "$TMP/range.toml" "range.toml:19: field 'perturbation.friction' must be a number in \[0, 0.9\]"
sed 's/^mass = 0.2/weight = 0.2/' "$SWEEP" >"$TMP/unknown.toml"
refused "$TMP/unknown.toml" "unknown.toml:20: unknown field 'perturbation.weight'"
sed 's/^aggregate = "mean"/aggregate = "cvar:2"/' "$SWEEP" >"$TMP/agg.toml"
refused "$TMP/agg.toml" "agg.toml:29: field 'robustness.aggregate': unknown aggregate"
echo "ok: robust sweep identical with 1 and 2 workers and after kill -9; perturbed evaluation reproduced"
