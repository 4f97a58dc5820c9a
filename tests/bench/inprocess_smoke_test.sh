#!/usr/bin/env bash
# Smoke test of ercs-bench-inprocess (label `bench`): a tiny sweep with one
# worker, then the in-process loop over its stored evaluations must re-run
# every one of them and reproduce every fitness bit for bit.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
SWEEP=$TMP/smoke.toml
cat >"$SWEEP" <<'TOML'
name = "bench-smoke"
seed = 9
morphologies = ["snake-1", "starfish-0"]
tasks = ["level", "rotation"]
[ga]
population = 6
generations = 2
elitism = 2
[simulation]
locomotion_seconds = 2
rotation_seconds = 1
TOML
run_sweep "$TMP/smoke.db" 1 || fail "sweep failed"
"$BIN/ercs-bench-inprocess" --db "$TMP/smoke.db" --json >"$TMP/inprocess.json" 2>"$TMP/inprocess.log" ||
  fail "ercs-bench-inprocess exited with status $? ($(cat "$TMP/inprocess.log"))"
ran=$(python3 -c "import json; print(json.load(open('$TMP/inprocess.json'))['evaluations'])")
mismatches=$(python3 -c "import json; print(json.load(open('$TMP/inprocess.json'))['mismatches'])")
stored=$(stat "$TMP/smoke.db" evaluations)
[ "$ran" = "$stored" ] || fail "re-ran $ran evaluations, the ledger holds $stored"
[ "$mismatches" = 0 ] || fail "$mismatches fitnesses differ"
# --limit re-runs a prefix
"$BIN/ercs-bench-inprocess" --db "$TMP/smoke.db" --limit 5 --json >"$TMP/limit.json" || fail "--limit failed"
[ "$(python3 -c "import json; print(json.load(open('$TMP/limit.json'))['evaluations'])")" = 5 ] ||
  fail "--limit 5 did not re-run 5 evaluations"
echo "ok: $ran evaluations reproduced"
