#!/usr/bin/env bash
# The optimizer comparison run in parts (deploy/sweeps/optimizers-500-*.toml,
# optimizers.toml split by tasks, each in a database of its own as on a fresh
# machine) and joined by tests/bench/merge_optimizers.py gives the whole
# file's optimizer tables byte for byte; and the parts differ from the whole
# file only in their name, tasks and comments (the parts at 1,500 and the
# file at 5,000 in generations too). Each file is shrunk the same
# way (two cheap bodies, 2 replicates, a small GA, 1 s simulations).
source "$(dirname "$0")/lib.sh"
need_tool python3
parts=(level-rotation slippery-weighted unlevel-rough)

# the shipped parts are the whole file but for name, tasks and comments; the
# parts at 1,500 and the file at 5,000 differ from it in generations too
python3 - "$SRC/deploy/sweeps" "${parts[@]}" <<'PY' || fail "a part differs from optimizers.toml"
import re, sys
d, parts = sys.argv[1], sys.argv[2:]
def settings(path, generations=10):
    t = re.sub(r'(?m)#.*$', '', open(path).read())
    t = re.sub(r'(?m)^(name|tasks) = .*$', '', t)
    t = re.sub(r'(?m)^generations = %d *$' % generations, 'generations = 10', t)
    return [l.rstrip() for l in t.splitlines() if l.strip()]
def tasks(path):
    return re.findall(r'"(\w+)"', re.search(r'(?m)^tasks = \[(.*)\]', open(path).read()).group(1))
def name(path):
    return re.search(r'(?m)^name = "(.*)"', open(path).read()).group(1)
whole = settings(f"{d}/optimizers.toml")
every = tasks(f"{d}/optimizers.toml")
def check(files, generations, prefix):
    covered = []
    for f in files:
        if settings(f, generations) != whole:
            sys.exit(f"{f}: settings differ from optimizers.toml (but for name, tasks and generations = {generations})")
        if name(f) != prefix + "-".join(tasks(f)):
            sys.exit(f"{f}: its name {name(f)} does not say its tasks")
        covered += tasks(f)
    if covered != every:
        sys.exit(f"the parts at {generations} generations cover {covered}, optimizers.toml {every}")
check([f"{d}/optimizers-500-{p}.toml" for p in parts], 10, "optimizers-500-")
check([f"{d}/optimizers-1500-{t}.toml" for t in every], 30, "optimizers-1500-")
if settings(f"{d}/optimizers-5000.toml", 100) != whole or tasks(f"{d}/optimizers-5000.toml") != every:
    sys.exit("optimizers-5000.toml: settings differ from optimizers.toml (but for name and generations = 100)")
PY

# shrink FILE OUT: snake-1 and starfish-0, 2 replicates, population 6 x 2
# generations, elitism 2, 1 s simulations; every other setting the file's
shrink() {
  python3 - "$1" "$2" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
t = re.sub(r'(?ms)^morphologies = \[.*?\]', 'morphologies = ["snake-1", "starfish-0"]', t)
t = re.sub(r'(?m)^replicates = \d+', 'replicates = 2', t)
t = re.sub(r'(?m)^population = \d+', 'population = 6', t)
t = re.sub(r'(?m)^generations = \d+', 'generations = 2', t)
t = re.sub(r'(?m)^elitism = \d+', 'elitism = 2', t)
assert '[simulation]' not in t, 'shipped file has a [simulation] section: extend shrink()'
t += '\n[simulation]\nlocomotion_seconds = 1\nrotation_seconds = 1\n'
open(sys.argv[2], 'w').write(t)
PY
}
shrink "$SRC/deploy/sweeps/optimizers.toml" "$TMP/whole.toml" || fail "shrinking optimizers.toml"
SWEEP=$TMP/whole.toml run_sweep "$TMP/whole.db" 2 || fail "the whole sweep failed"
"$BIN/ercs-query" --db "$TMP/whole.db" report --no-gaits --gnuplot "" --out "$TMP/whole" >/dev/null ||
  fail "report of the whole sweep"
dirs=()
for p in "${parts[@]}"; do
  shrink "$SRC/deploy/sweeps/optimizers-500-$p.toml" "$TMP/$p.toml" || fail "shrinking part $p"
  SWEEP=$TMP/$p.toml run_sweep "$TMP/$p.db" 2 || fail "part $p failed"
  "$BIN/ercs-query" --db "$TMP/$p.db" report --no-gaits --gnuplot "" --out "$TMP/$p" >/dev/null ||
    fail "report of part $p"
  dirs+=("$TMP/$p")
done
python3 "$SRC/tests/bench/merge_optimizers.py" "${dirs[@]}" --out "$TMP/merged" >"$TMP/merge.log" 2>&1 ||
  fail "merge_optimizers.py: $(tail -3 "$TMP/merge.log")"
for f in optimizer_summary.csv optimizer_curves.csv; do
  cmp -s "$TMP/whole/$f" "$TMP/merged/$f" || fail "$f of the joined parts differs from the whole sweep's:
$(diff "$TMP/whole/$f" "$TMP/merged/$f" | head -5)"
done
rows=$(($(wc -l <"$TMP/whole/optimizer_summary.csv") - 1))
[ "$rows" -eq $((2 * 6 * 3)) ] || fail "the whole sweep's summary has $rows rows, not 2 bodies x 6 tasks x 3 optimizers"
grep -q '^| cmaes | 12 |' "$TMP/merged/summary.md" || fail "summary.md does not count 12 pairs for cmaes:
$(cat "$TMP/merged/summary.md")"
# a pair in two parts is refused, naming it
python3 "$SRC/tests/bench/merge_optimizers.py" "$TMP/${parts[0]}" "$TMP/${parts[0]}" --out "$TMP/twice" \
  >"$TMP/twice.log" 2>&1 && fail "merging a part with itself was accepted"
grep -q "snake-1 at level is in both" "$TMP/twice.log" || fail "unclear refusal: $(cat "$TMP/twice.log")"
echo "ok: the 3 parts joined equal the whole comparison ($rows summary rows)"
