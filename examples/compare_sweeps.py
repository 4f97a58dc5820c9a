#!/usr/bin/env python3
"""Two sweeps' best fitness per (morphology, task), side by side.

    python3 examples/compare_sweeps.py DB_A SWEEP_A DB_B SWEEP_B

With replicates, the mean over replicates of each pair's best.
"""
import sys

import ercs

if len(sys.argv) != 5:
    sys.exit(__doc__)
db_a, sweep_a, db_b, sweep_b = sys.argv[1:]
frames = []
for db, sweep in ((db_a, sweep_a), (db_b, sweep_b)):
    with ercs.open(db) as ledger:
        best = ledger.best(sweep)
    frames.append(best.groupby(["morphology", "task"])["best_fitness"].mean())
both = frames[0].to_frame("a").join(frames[1].to_frame("b"), how="outer")
both["b - a"] = both["b"] - both["a"]
both = both.reset_index()
both["task"] = both["task"].map(lambda t: ercs.TASKS[int(t)])
print(f"a = {sweep_a} ({db_a}), b = {sweep_b} ({db_b})")
print(both.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
