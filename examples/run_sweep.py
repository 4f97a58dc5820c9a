#!/usr/bin/env python3
"""Runs a sweep with 2 local workers and prints each experiment's best.

    python3 examples/run_sweep.py SWEEP.toml DB
"""
import subprocess
import sys

import ercs

if len(sys.argv) != 3:
    sys.exit(__doc__)
sweep_file, db = sys.argv[1:]
master = ercs.find_binary("ercs-master")
done = subprocess.run([master, "run", "--sweep", sweep_file, "--db", db, "--local-workers", "2"],
                      capture_output=True, text=True)
if done.returncode != 0:
    sys.exit(f"ercs-master run exited {done.returncode}:\n{done.stderr[-2000:]}")
with ercs.open(db) as ledger:
    name = ledger.sweeps()["name"].iloc[-1]
    best = ledger.best(name)
    print(best[["experiment", "morphology", "task", "replicate", "best_fitness", "generation"]].to_string(index=False))
