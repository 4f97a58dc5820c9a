#!/usr/bin/env bash
# The report of a real sweep with 3 replicates: findings at the budget of 10
# generations and at everything stored (11), bootstrap intervals per
# (morphology, task), verdicts, convergence, and each experiment's budget
# adding up to the evaluations the ledger holds; the page's first screen,
# photographed by headless Chromium at 1400 x 1000, shows the heat map
# beside the report's Tables A.1-A.3 and the verdicts, with no horizontal
# scroll bar (skipped, with a message, where chromium is missing).
source "$(dirname "$0")/lib.sh"
cat >"$TMP/rep.toml" <<'TOML'
name = "replicates"
seed = 5
experiment_seeds = "identity"
morphologies = ["snake-1", "snake-2", "starfish-0", "starfish-1", "insect-0", "insect-1"]
tasks = ["level", "rotation"]
replicates = 3

[ga]
population = 4
generations = 11
elitism = 1

[simulation]
locomotion_seconds = 1
rotation_seconds = 1
TOML
SWEEP=$TMP/rep.toml run_sweep "$TMP/rep.db" 2 || fail "sweep failed"
"$BIN/ercs-query" --db "$TMP/rep.db" report --no-gaits --gnuplot "" --out "$TMP/report" >"$TMP/report.log" 2>&1 ||
  fail "report failed: $(tail -3 "$TMP/report.log")"
R=$TMP/report
# two budgets: 10 and everything stored (11)
for g in 10 11; do
  grep -q "^$g,best type at level,starfish," "$R/verdicts.csv" || fail "no verdict on the best type at $g generations"
  grep -q "^$g,best instance at rotation,starfish-3," "$R/verdicts.csv" || fail "no best-instance verdict at $g"
  grep -q "^$g,H1: " "$R/verdicts.csv" || fail "no H1 verdict at $g"
done
grep -q "^10 generations: " <(sed 's/<[^>]*>/\n/g' "$R/index.html") || fail "the page does not show the 10-generation findings"
grep -q "statements this report cannot make" "$R/index.html" && fail "3 replicates, yet the page says it cannot state things"
# 3 replicates: every (morphology, task) has a bootstrap interval around its mean
awk -F, 'NR > 1 && $1 == 11 { if ($6 != 3 || $8 == "" || $9 == "" || $8 > $7 || $9 < $7) bad = 1; n++ }
         END { exit !(n == 12 && !bad) }' "$R/replicate_stats.csv" || fail "replicate_stats.csv lacks intervals"
# type tests use instances (each instance's replicate mean), not pooled replicates
awk -F, 'NR > 1 && ($3 != "instances" || $5 != 6) { exit 1 }' "$R/type_tests.csv" || fail "type tests pool replicates"
# the budgets add up to what the ledger evaluated
total=$(awk -F, 'NR > 1 { s += $9 } END { print s }' "$R/budgets.csv")
[ "$total" -eq "$(stat "$TMP/rep.db" evaluations)" ] || fail "budgets.csv counts $total evaluations"
awk -F, 'NR > 1 && ($7 != 11 || $8 != 44) { exit 1 }' "$R/budgets.csv" || fail "each experiment bred 11 x 4 chromosomes"
# convergence: 3 types x 2 tasks x 11 generations
[ "$(($(wc -l <"$R/convergence.csv") - 1))" -eq 66 ] || fail "convergence.csv has $(wc -l <"$R/convergence.csv") lines"
# one optimizer: no comparison, one line saying what it needs
ls "$R"/optimizer_*.csv >/dev/null 2>&1 && fail "optimizer tables for a sweep of one optimizer"
grep -q "This sweep runs one optimizer (ga): comparing optimizers needs an optimizers" "$R/index.html" ||
  fail "the page does not say the comparison needs an optimizers axis"
echo "ok: report with replicates ($(wc -l <"$R/verdicts.csv") verdict lines)"

# the first screen (issue 32): the page as written, with a script appended
# that only measures where its parts are
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -n "$browser" ]; then
  grep -q 'id="headline-map"' "$R/index.html" || fail "the page has no headline heat map"
  grep -q 'id="report-map"' "$R/index.html" || fail "the page has no map of the report's tables"
  grep -q 'id="verdicts-summary"' "$R/index.html" || fail "the page has no verdicts summary"
  sed 's#</body>#<script>const r = id => document.getElementById(id).getBoundingClientRect(); const e = document.documentElement;\
document.body.setAttribute("data-measured", [e.scrollWidth > e.clientWidth ? "overflow" : "fits", Math.round(r("headline-map").bottom), Math.round(r("report-map").bottom), Math.round(r("verdicts-summary").top)].join(" "));</script></body>#' \
    "$R/index.html" >"$R/measured.html"
  chrome() {
    timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-background-networking \
      --disable-component-update --disable-sync --no-first-run --user-data-dir="$(mktemp -d "$TMP/profile.XXXXXX")" \
      --window-size=1400,1000 "$@" 2>>"$TMP/chromium.log"
  }
  read -r fits map report verdicts < <(chrome --dump-dom "file://$R/measured.html" | grep -o 'data-measured="[^"]*"' |
    sed 's/data-measured="//; s/"$//')
  [ "$fits" = fits ] || fail "the first screen has a horizontal scroll bar (${fits:-not measured})"
  [ "$map" -le 1000 ] && [ "$report" -le 1000 ] || fail "the heat maps end below the first screen ($map, $report px)"
  [ "$verdicts" -lt 1000 ] || fail "the verdicts start below the first screen ($verdicts px)"
  chrome --screenshot="$TMP/first-screen.png" "file://$R/index.html" >/dev/null
  [ "$(head -c 8 "$TMP/first-screen.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "no screenshot"
  echo "first screen: no horizontal scroll, maps end at $map and $report px, verdicts start at $verdicts px"
else
  echo "note: no chromium on PATH (deploy/install-deps.sh installs it): the first-screen check was skipped"
fi
