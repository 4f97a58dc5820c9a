#!/usr/bin/env python3
"""The sweeps in a ledger, their best individuals and last generation's statistics.

    python3 examples/query.py DB [SWEEP]
"""
import sys

import ercs

if len(sys.argv) not in (2, 3):
    sys.exit(__doc__)
with ercs.open(sys.argv[1]) as ledger:
    sweeps = ledger.sweeps()
    print(sweeps[["name", "finished", "created_at"]].to_string(index=False))
    names = [sys.argv[2]] if len(sys.argv) == 3 else list(sweeps["name"])
    for name in names:
        best = ledger.best(name)
        print(f"\n{name}: {len(best)} experiments, best fitness {best['best_fitness'].max():.4f}")
        gens = ledger.generations(name)
        last = gens[gens["generation"] == gens["generation"].max()]
        print(last[["experiment", "morphology", "task", "generation", "evaluated", "best", "mean"]]
              .to_string(index=False))
