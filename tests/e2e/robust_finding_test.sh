#!/usr/bin/env bash
# tests/bench/robust_finding.sh and robust_gain.py (issue 15's finding) on
# tiny.toml against robust.toml (the same sweep trained on 3 scenarios): both
# sets of champions meet the same panel draws, the gains are robust minus
# nominal of the panel's own numbers, a second run evaluates nothing, and
# panels with different seeds are refused as a comparison.
source "$(dirname "$0")/lib.sh"

run_finding() {
  ERCS_BIN_DIR=$BIN bash "$SRC/tests/bench/robust_finding.sh" --nominal "$TMP/nominal.db" --robust "$TMP/robust.db" \
    --sweep "$SRC/tests/e2e/tiny.toml" --robust-sweep "$SRC/tests/e2e/robust.toml" --scenarios 10 --tasks own \
    --workers 2 --out "$TMP/out" >>"$TMP/finding.log" 2>&1
}
run_finding || fail "robust_finding.sh failed"
grep -q '^4 champion pairs, 4 instances' "$TMP/out/robust_gain.md" || fail "expected 4 champion pairs"
for step in train-nominal train-robust panel-nominal panel-robust; do
  grep -q "^$step: .* exit 0" "$TMP/out/times.txt" || fail "no wall time for $step"
done
python3 - "$TMP/out" <<'PY' || fail "robust_gain.py's numbers are not the panels'"
import csv, json, math, os, sys
out = sys.argv[1]
nom = json.load(open(os.path.join(out, "nominal.json")))
rob = json.load(open(os.path.join(out, "robust.json")))
assert nom["perturbation"] == rob["perturbation"] and nom["seed"] == rob["seed"], "panels differ"
key = lambda r: (r["morphology"], r["task"])
n = {key(r): r for r in nom["rows"]}
r = {key(x): x for x in rob["rows"]}
assert set(n) == set(r) and len(n) == 4, sorted(n)
pairs = list(csv.DictReader(open(os.path.join(out, "robust_gain_pairs.csv"))))
assert len(pairs) == 4, len(pairs)
for p in pairs:
    k = next(k for k in n if k[0] == p["morphology"] and k[1].split()[0].lower() == p["task"])
    for m in ("nominal", "mean", "cvar10"):
        assert float(p[f"{m}_gain"]) == r[k][m] - n[k][m], (p, m)
summary = {(s["task"], s["type"]): s for s in csv.DictReader(open(os.path.join(out, "robust_gain.csv")))}
for task in ("level", "rotation"):
    mine = [p for p in pairs if p["task"] == task]
    want = sum(float(p["mean_gain"]) for p in mine) / len(mine)
    assert math.isclose(float(summary[(task, "all")]["mean_gain"]), want, rel_tol=1e-12), task
    # two instances per task: too few for an interval
    assert summary[(task, "all")]["mean_gain_ci_low"] == "nan"
assert summary[("all", "all")]["instances"] == "4"
PY
evals() { "$BIN/ercs-query" --db "$1" --json stats | python3 -c 'import json,sys; print(json.load(sys.stdin)["evaluations"])'; }
before="$(evals "$TMP/nominal.db") $(evals "$TMP/robust.db")"
run_finding || fail "second robust_finding.sh run failed"
[ "$before" = "$(evals "$TMP/nominal.db") $(evals "$TMP/robust.db")" ] || fail "a second run evaluated again"

# Another panel seed: not the same draws, so not a comparison.
"$BIN/ercs-master" panel --db "$TMP/robust.db" --scenarios 10 --tasks own --seed 99 --local-workers 1 \
  --bind "tcp://127.0.0.1:$(free_port)" >>"$TMP/panel.log" 2>&1 || fail "seed-99 panel failed"
"$BIN/ercs-query" --db "$TMP/robust.db" --json robustness >"$TMP/robust99.json"
set +e
python3 "$SRC/tests/bench/robust_gain.py" "$TMP/out/nominal.json" "$TMP/robust99.json" 2>"$TMP/err.log"; rc=$?
set -e
[ $rc -ne 0 ] || fail "panels with different seeds were compared"
grep -q "differ in 'seed'" "$TMP/err.log" || fail "the refusal does not name the seed: $(cat "$TMP/err.log")"
echo "ok: robust_finding.sh on tiny/robust: $(sed -n 1p "$TMP/out/robust_gain.md")"
