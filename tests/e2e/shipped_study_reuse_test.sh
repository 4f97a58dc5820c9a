#!/usr/bin/env bash
# The shipped study files share what their comments say they share:
# study-pilot-30.toml's and optimizers.toml's `ga` experiments are the
# pilot's (study-pilot.toml) bit for bit, so in the pilot's database their
# first generations are reused, not evaluated again (docs/study.md,
# docs/optimizers.md). Each file is shrunk the same way (one pair, a small
# GA, short simulations); every other setting is the shipped file's.
source "$(dirname "$0")/lib.sh"

# shrink FILE OUT GENERATIONS: the shipped file on snake-1 at level, 1
# replicate, population 6, elitism 2, 1 s simulations
shrink() {
  python3 - "$1" "$2" "$3" <<'PY'
import re, sys
src, out, gens = sys.argv[1], sys.argv[2], sys.argv[3]
t = open(src).read()
t = re.sub(r'(?ms)^morphologies = \[.*?\]', 'morphologies = ["snake-1"]', t)
t = re.sub(r'(?m)^tasks = \[.*\]', 'tasks = ["level"]', t)
t = re.sub(r'(?m)^replicates = \d+', 'replicates = 1', t)
t = re.sub(r'(?m)^population = \d+', 'population = 6', t)
t = re.sub(r'(?m)^generations = \d+', 'generations = ' + gens, t)
t = re.sub(r'(?m)^elitism = \d+', 'elitism = 2', t)
assert '[simulation]' not in t, 'shipped file has a [simulation] section: extend shrink()'
t += '\n[simulation]\nlocomotion_seconds = 1\n'
open(out, 'w').write(t)
PY
}
shrink "$SRC/deploy/sweeps/study-pilot.toml" "$TMP/pilot.toml" 2 || fail "shrinking the pilot"
shrink "$SRC/deploy/sweeps/study-pilot-30.toml" "$TMP/p30.toml" 4 || fail "shrinking study-pilot-30"
shrink "$SRC/deploy/sweeps/optimizers.toml" "$TMP/opt.toml" 2 || fail "shrinking optimizers"
q() { sqlite3 -readonly "$TMP/s.db" "$1"; }
SWEEP=$TMP/pilot.toml run_sweep "$TMP/s.db" 2 || fail "pilot failed"
pilot_jobs=$(q "SELECT count(*) FROM jobs j JOIN sweeps s ON s.id = j.sweep_id WHERE s.name = 'study'")
[ "$pilot_jobs" -gt 6 ] || fail "the pilot has $pilot_jobs jobs"
# reused results of sweep NAME (the 'reused' events)
reused() { q "SELECT count(*) FROM events e JOIN sweeps s ON s.id = e.sweep_id WHERE s.name = '$1' AND e.kind = 'reused'"; }
SWEEP=$TMP/p30.toml run_sweep "$TMP/s.db" 2 || fail "study-30 failed"
[ "$(reused study-30)" -eq "$pilot_jobs" ] ||
  fail "study-30 reused $(reused study-30) of the pilot's $pilot_jobs jobs (its first 2 generations are the pilot's)"
SWEEP=$TMP/opt.toml run_sweep "$TMP/s.db" 2 || fail "optimizers failed"
ga_jobs=$(q "SELECT count(*) FROM jobs j JOIN sweeps s ON s.id = j.sweep_id JOIN experiments x ON x.sweep_id = j.sweep_id AND x.idx = j.experiment WHERE s.name = 'optimizers-500' AND x.optimizer = 'ga'")
[ "$ga_jobs" -eq "$pilot_jobs" ] || fail "the optimizers sweep's ga arm has $ga_jobs jobs, the pilot $pilot_jobs"
[ "$(reused optimizers-500)" -eq "$ga_jobs" ] ||
  fail "the optimizers sweep reused $(reused optimizers-500) results, not its $ga_jobs ga jobs"
echo "ok: study-30 and the optimizers' ga arm reuse all $pilot_jobs of the shrunk pilot's jobs"
