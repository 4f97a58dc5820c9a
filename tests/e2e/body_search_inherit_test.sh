#!/usr/bin/env bash
# A body search with inherit_genes (issue 30 item 3): each child of outer
# generation 1 starts its inner search from its first parent's best genes
# (generation 1's stored sweep file carries them as [[seed_genes]]): the
# first chromosome of the child's generation 0 is the parent's best, mapped
# spine by spine; elites carry no seed (the same inner search as before,
# its results reused). A run with 1 worker and one with 2 export the same.
source "$(dirname "$0")/lib.sh"
# Debian's interpreter, for which python3-pandas is built (as tests/python)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=$(command -v python3)
"$PY" -c 'import pandas' 2>/dev/null || fail "python3-pandas is missing for $PY: run deploy/install-deps.sh"
SWEEP=$SRC/tests/e2e/bodies.toml
awk '/^\[body_search\]/ {print; print "inherit_genes = true"; next} {print}' "$SWEEP" >"$TMP/inherit.toml"
awk '/^\[body_search\]/ {b = 1} b && /^generations = / {$0 = "generations = 2"} {print}' "$TMP/inherit.toml" >"$TMP/i2.toml"
grep -q "^inherit_genes = true$" "$TMP/i2.toml" || fail "could not write the inheriting search file"
for n in 1 2; do
  "$BIN/ercs-master" run --sweep "$TMP/i2.toml" --db "$TMP/w$n.db" --local-workers "$n" >"$TMP/w$n.log" 2>&1 ||
    fail "the inheriting search with $n worker(s) failed: $(tail -5 "$TMP/w$n.log")"
done
for g in 0 1; do
  "$BIN/ercs-query" --db "$TMP/w1.db" --sweep "bodies.g$g" export --csv >"$TMP/a$g.csv"
  "$BIN/ercs-query" --db "$TMP/w2.db" --sweep "bodies.g$g" export --csv >"$TMP/b$g.csv"
  cmp -s "$TMP/a$g.csv" "$TMP/b$g.csv" || fail "outer generation $g differs between 1 and 2 workers"
done
PYTHONPATH=$SRC/python "$PY" - "$TMP/w1.db" <<'PY' || fail "the seeds are not the parents' best genes"
import sys
import ercs

db = ercs.open(sys.argv[1])
text = db.config_text("bodies.g1")
assert "[[seed_genes]]" in text, text
bodies = db.bodies("bodies")
g0, g1 = bodies[bodies.generation == 0], bodies[bodies.generation == 1]
best0 = db.best("bodies.g0").set_index("morphology")
ind1 = db.individuals("bodies.g1")
seeded = 0
for _, child in g1.iterrows():
    first = ind1[(ind1.morphology == child.body) & (ind1.generation == 0) & (ind1["index"] == 0)]
    if child.operators == "elite":
        # no seed: the same inner search as in generation 0 (its results reused)
        ind0 = db.individuals("bodies.g0")
        before = ind0[(ind0.morphology == child.body) & (ind0.generation == 0) & (ind0["index"] == 0)]
        assert list(first.iloc[0].genes) == list(before.iloc[0].genes), f"elite {child.body} was seeded"
        continue
    parent = g0[g0.idx == child.parent_a].iloc[0].body
    want = best0.loc[parent].genes
    got = first.iloc[0].genes
    assert all(got[j] == want[j % len(want)] for j in range(len(got))), (child.body, parent, got, want)
    seeded += 1
assert seeded >= 1, "no child was seeded"
print(f"ok: {seeded} children started from their parents' best genes")
PY
echo "ok: an inheriting body search: seeds are the parents' best genes, the same export with 1 and 2 workers"
