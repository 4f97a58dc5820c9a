#!/usr/bin/env bash
# Smoke test of tests/bench/scene_calibration.sh (label `bench`, seconds): one
# value per constant beside today's at one seed on three instances with 1 s
# simulations runs the bench, grows a grid whose choice is at its end, gates
# on the motionless snake-1 and names a choice per constant.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
ERCS_BIN="$BIN" WEIGHTS="5.4" BLOCKS="2" CLEARANCES="1.85" SEEDS="5" \
  bash "$SRC/tests/bench/scene_calibration.sh" "$TMP/cal" --seconds 1 \
  --instances snake-0,snake-1,starfish-0 --population 4 --generations 2 >"$TMP/cal.log" 2>&1 ||
  { tail -20 "$TMP/cal.log"; fail "scene_calibration.sh failed"; }
md=$TMP/cal/calibration.md
for c in "weight_mass (kg)" "block_scale" "spawn clearance (m)"; do
  grep -qF "**Chosen: $c = " "$md" || grep -qF "**No value of $c passes" "$md" || fail "no choice for $c"
done
grep -qF '## Spearman against Tables A.1-A.3 (read after the choices)' "$md" || fail "no Spearman section"
# a two-value grid is always chosen at an end: the grid grew at least once
[ "$(grep -c '^weight seed 5' "$TMP/cal/wall-times.txt")" -ge 2 ] || fail "the weight grid did not grow"
# the clearance is a two-way choice: it never grows
[ "$(grep -c '^clearance seed 5' "$TMP/cal/wall-times.txt")" -eq 1 ] || fail "the spawn height grew"
# every run has its motionless gate row at weighted
for run in $(tail -n +2 "$TMP/cal/scores-weight-5.csv" | cut -d, -f1 | sort -u); do
  grep -q "^$run,weighted," "$TMP/cal/motionless-weight.csv" || fail "no motionless row for $run"
done
# today's values are run once per seed and instance (the bench's default)
[ "$(grep -c '^default,' "$TMP/cal/scores-weight-5.csv")" -eq 3 ] || fail "the default is not in scores-weight-5.csv once per instance"
echo "ok: $(grep -E '^\*\*Chosen' "$md" | tr '\n' ' ')"
