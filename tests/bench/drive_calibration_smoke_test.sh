#!/usr/bin/env bash
# Smoke test of tests/bench/drive_calibration.sh (label `bench`, seconds): a
# two-value grid at one seed on three instances with 1 s simulations runs the
# bench, the motionless gate and the analysis, which names a choice and
# writes the agreement table and its data.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
ERCS_BIN="$BIN" RATIOS="1 10" SEEDS="5" bash "$SRC/tests/bench/drive_calibration.sh" "$TMP/cal" --seconds 1 \
  --instances snake-0,snake-1,starfish-0 --population 4 --generations 2 >"$TMP/cal.log" 2>&1 ||
  { tail -20 "$TMP/cal.log"; fail "drive_calibration.sh failed"; }
grep -qE '^\*\*Chosen: R = (1|10)\*\*' "$TMP/cal/calibration.md" || fail "no choice in calibration.md"
grep -qF '## The agreement curve' "$TMP/cal/calibration.md" || fail "no agreement curve"
[ "$(wc -l <"$TMP/cal/agreement.dat")" -eq 3 ] || fail "agreement.dat: expected a header and 2 rows"
[ "$(grep -c ',level,' "$TMP/cal/motionless.csv")" -eq 3 ] || fail "motionless gate: expected servo and 2 ratios"
echo "ok: $(grep -E '^\*\*Chosen' "$TMP/cal/calibration.md")"
