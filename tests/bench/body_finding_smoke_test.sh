#!/usr/bin/env bash
# Smoke test of tests/bench/body_finding.sh (label `bench`, seconds): two
# tasks x two tiny body searches, their champions and the hand-drawn bodies
# out of sample, and the finding's tables: every search has its champion
# row and trait row, every champion was run fresh, the summary has its
# sections.
source "$ERCS_SOURCE_DIR/tests/e2e/lib.sh"
bash "$SRC/tests/bench/body_finding.sh" "$TMP/bf" --tasks "level rough" --replicates 2 --population 4 \
  --generations 2 --fresh 2 --inner-population 4 --inner-generations 2 --seconds 1 >"$TMP/bf.log" 2>&1 ||
  { tail -20 "$TMP/bf.log"; fail "body_finding.sh failed"; }
[ "$(wc -l <"$TMP/bf/searches.txt")" -eq 4 ] || fail "not four searches"
[ "$(tail -n +2 "$TMP/bf/champions.csv" | wc -l)" -eq 4 ] || fail "not four champion rows"
[ "$(tail -n +2 "$TMP/bf/traits.csv" | wc -l)" -eq 4 ] || fail "not four trait rows"
# each search's outer generations are in generations.csv (2 each)
[ "$(tail -n +2 "$TMP/bf/generations.csv" | wc -l)" -eq 8 ] || fail "not 8 generation rows"
while read -r task _ name champion; do
  grep -q "$champion" "$TMP/bf/fresh-$task.json" || case $champion in
    snake-* | starfish-* | insect-*) grep -q "\"$champion\"" "$TMP/bf/fresh-$task.json" || fail "$champion not fresh" ;;
    *) fail "$name's champion $champion was not run fresh" ;;
  esac
done <"$TMP/bf/searches.txt"
for s in "## Champions against the best hand-drawn body" "## Traits:" "## Raw best and mean"; do
  grep -qF "$s" "$TMP/bf/summary.md" || fail "summary.md has no '$s'"
done
# running it again resumes every finished search: nothing is evaluated again
# and the tables are the same
evals() { "$BIN/ercs-query" --db "$TMP/bf/bodies.db" --sweep bodies-fresh-rough stats --json | grep '"evaluations"'; }
before=$(evals)
cp "$TMP/bf/champions.csv" "$TMP/champions-1.csv"
bash "$SRC/tests/bench/body_finding.sh" "$TMP/bf" --tasks "level rough" --replicates 2 --population 4 \
  --generations 2 --fresh 2 --inner-population 4 --inner-generations 2 --seconds 1 >"$TMP/bf2.log" 2>&1 ||
  { tail -20 "$TMP/bf2.log"; fail "body_finding.sh failed when run again"; }
[ "$(evals)" = "$before" ] || fail "the second run evaluated again ($before, then $(evals))"
cmp -s "$TMP/champions-1.csv" "$TMP/bf/champions.csv" || fail "the second run's champions.csv differs"
# the inheriting variant in the same database, compared seed by seed
bash "$SRC/tests/bench/body_finding.sh" "$TMP/inh" --db "$TMP/bf/bodies.db" --tasks level --replicates 2 \
  --population 4 --generations 2 --fresh 2 --inner-population 4 --inner-generations 2 --seconds 1 --inherit \
  --names inherit >"$TMP/inh.log" 2>&1 || { tail -20 "$TMP/inh.log"; fail "body_finding.sh --inherit failed"; }
grep -q "^inherit_genes = true$" "$TMP/inh/files/inherit-level-r1.toml" || fail "--inherit did not set inherit_genes"
python3 "$SRC/tests/bench/body_finding_compare.py" "$TMP/bf" "$TMP/inh" --task level >"$TMP/compare.md" ||
  fail "body_finding_compare.py failed"
[ "$(grep -c '^| [12] |' "$TMP/compare.md")" -eq 2 ] || fail "the comparison has not a row per seed: $(cat "$TMP/compare.md")"
grep -qE "\*\*(helps|hurts|undecided)\*\*" "$TMP/compare.md" || fail "the comparison states no verdict"
echo "ok: $(grep -c . "$TMP/bf/champions.csv") champion lines; the inheriting variant compared"
