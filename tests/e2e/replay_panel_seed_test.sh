#!/usr/bin/env bash
# A panel's evaluation replays bit for bit in an identity-seeded sweep whose
# scenes draw from the job seed (spawn_jitter): the panel seeds its jobs with
# the experiment's seed key, as training does, and `ercs-worker replay
# --panel` must rebuild the same seed (not the experiment index).
source "$(dirname "$0")/lib.sh"
SWEEP="$TMP/jitter.toml"
sed -e 's/^name = "tiny"/name = "jitter"/' -e 's/^seed = 7/seed = 7\nexperiment_seeds = "identity"/' \
  -e 's/^rotation_seconds = 2/rotation_seconds = 2\nspawn_jitter = 0.5/' -e 's/^generations = 3/generations = 2/' \
  "$SRC/tests/e2e/tiny.toml" >"$SWEEP"
grep -q 'experiment_seeds = "identity"' "$SWEEP" && grep -q 'spawn_jitter = 0.5' "$SWEEP" || fail "sweep file not made"

run_sweep "$TMP/s.db" 2 || fail "sweep failed"
"$BIN/ercs-master" panel --db "$TMP/s.db" --scenarios 2 --tasks own --perturbation "$SRC/tests/e2e/robust.toml" --local-workers 2 \
  --bind "tcp://127.0.0.1:$(free_port)" >>"$TMP/panel.log" 2>&1 || fail "panel failed"
panel=$(sqlite3 -readonly "$TMP/s.db" 'SELECT MAX(panel_id) FROM jobs')
for e in 0 1 2 3; do
  task=$(sqlite3 -readonly "$TMP/s.db" "SELECT task FROM experiments WHERE idx = $e")
  for scenario in "" "--scenario 1"; do
    "$BIN/ercs-worker" replay --db "$TMP/s.db" --experiment $e --panel "$panel" --task "$task" $scenario \
      --out "$TMP/r$e" >"$TMP/replay.log" 2>&1 || fail "replay of experiment $e $scenario failed: $(tail -3 "$TMP/replay.log")"
    grep -q "fitness reproduced bit for bit" "$TMP/replay.log" ||
      fail "experiment $e $scenario on panel $panel did not reproduce: $(grep -i fitness "$TMP/replay.log" | head -3)"
  done
done
echo "ok: 8 panel evaluations of an identity-seeded, jittered sweep replay bit for bit"
