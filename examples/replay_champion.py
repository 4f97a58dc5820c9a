#!/usr/bin/env python3
"""Replays each experiment's champion, checks its fitness bit for bit, and
writes its gait viewer (OUT_DIR/experiment-N.html, open it in a browser).

    python3 examples/replay_champion.py DB SWEEP OUT_DIR

Exits 1 if any champion's fitness is not reproduced exactly.
"""
import os
import sys

import ercs

if len(sys.argv) != 4:
    sys.exit(__doc__)
db, sweep, out_dir = sys.argv[1:]
os.makedirs(out_dir, exist_ok=True)
with ercs.open(db) as ledger:
    best = ledger.best(sweep)
differs = 0
for _, row in best.iterrows():
    r = ercs.replay(db, int(row["experiment"]), os.path.join(out_dir, f"experiment-{int(row['experiment'])}"),
                    sweep=sweep)
    differs += not r["same_bits"]
    print(f"{row['morphology']:<12} {ercs.TASKS[int(row['task'])]:<9} stored {r['stored']!r:<20} "
          f"replayed {r['replayed']!r:<20} {'same bits' if r['same_bits'] else 'DIFFERS'}  {r['html']}")
sys.exit(1 if differs else 0)
