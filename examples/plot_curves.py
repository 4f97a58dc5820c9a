#!/usr/bin/env python3
"""Best-so-far fitness per experiment against generation, as an SVG.

    python3 examples/plot_curves.py DB SWEEP OUT.svg

Written by hand (no plotting library needed); with matplotlib installed,
`ledger.generations(sweep).pivot(...)` plots the same in one line.
"""
import sys

import ercs

if len(sys.argv) != 4:
    sys.exit(__doc__)
db, sweep, out = sys.argv[1:]
with ercs.open(db) as ledger:
    gens = ledger.generations(sweep).dropna(subset=["best"])
if gens.empty:
    sys.exit(f"{db}: sweep {sweep!r} has no evaluated generation yet")
gens = gens.sort_values(["experiment", "generation"])
gens["best_so_far"] = gens.groupby("experiment")["best"].cummax()
W, H, M = 640, 400, 50
g_max = max(1, int(gens["generation"].max()))
f_lo, f_hi = float(gens["best_so_far"].min()), float(gens["best_so_far"].max())
f_hi = f_hi if f_hi > f_lo else f_lo + 1
x = lambda g: M + (W - 2 * M) * g / g_max
y = lambda f: H - M - (H - 2 * M) * (f - f_lo) / (f_hi - f_lo)
colours = ["#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666"]
parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<line x1="{M}" y1="{H - M}" x2="{W - M}" y2="{H - M}" stroke="black"/>',
         f'<line x1="{M}" y1="{M}" x2="{M}" y2="{H - M}" stroke="black"/>',
         f'<text x="{W / 2}" y="{H - 12}" text-anchor="middle">generation</text>',
         f'<text x="14" y="{H / 2}" transform="rotate(-90 14 {H / 2})" text-anchor="middle">best-so-far fitness</text>',
         f'<text x="{M - 4}" y="{y(f_lo) + 4}" text-anchor="end">{f_lo:.3g}</text>',
         f'<text x="{M - 4}" y="{y(f_hi) + 4}" text-anchor="end">{f_hi:.3g}</text>']
for k, (experiment, rows) in enumerate(gens.groupby("experiment")):
    points = " ".join(f"{x(g):.1f},{y(f):.1f}" for g, f in zip(rows["generation"], rows["best_so_far"]))
    label = f"{rows['morphology'].iloc[0]}/{ercs.TASKS[int(rows['task'].iloc[0])]}"
    parts.append(f'<polyline fill="none" stroke="{colours[k % len(colours)]}" stroke-width="2" points="{points}">'
                 f'<title>{label}</title></polyline>')
parts.append("</svg>")
with open(out, "w") as f:
    f.write("\n".join(parts) + "\n")
print(f"wrote {out}: {gens['experiment'].nunique()} curves over {g_max + 1} generations")
