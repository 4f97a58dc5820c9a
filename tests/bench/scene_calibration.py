#!/usr/bin/env python3
"""The scene constants' calibration (docs/simulation.md, "Calibration of the
scene constants (pre-registered)").

  tests/bench/scene_calibration.py --dir DIR --seeds "2009 2010 2011"
      [--report tables-A1-A3.csv]

Reads DIR/scores-PART-SEED.csv (ercs-bench-sensitivity --scores; runs named
PART-VALUE and `default`, today's values) and DIR/motionless-PART.csv, for the
parts weight, blocks and clearance. Writes DIR/calibration.md and
DIR/calibration.csv and prints the criterion, the gates and each choice; a
choice at an end of its grid prints `GROW PART VALUE` (the next step that
way), which tests/bench/scene_calibration.sh runs. The criterion reads the
score quantiles only; the Spearman against the report is computed after every
choice is written.
"""
import argparse
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from drive_calibration import (CRITERION_TASKS, FLOOR, INVALID_GATE, TYPES,  # noqa: E402
                               instance_scores, load_scores, quantiles)
from report_agreement import load, spearman  # noqa: E402

# part -> (the setting, today's value, criterion tasks, motionless gate tasks,
# grid step factor or None for a two-way choice)
PARTS = {
    "weight": ("weight_mass (kg)", 21.6, ["weighted"], ["weighted"], 2.0),
    "blocks": ("block_scale", 4.0, ["rough"], [], math.sqrt(2)),
    "clearance": ("spawn clearance (m)", 0.01, CRITERION_TASKS, ["level", "weighted"], None),
}


def value_of(name, default):
    return default if name == "default" else float(name.split("-", 1)[1])


def fmt(v):
    return f"{v:g}"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--seeds", required=True)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--report", default=os.path.join(here, "..", "..", "docs", "results", "report", "tables-A1-A3.csv"))
    a = ap.parse_args()
    report = load(a.report, "score")
    seeds = a.seeds.split()
    lines = ["# Scene constants calibration", "",
             f"GA seeds {', '.join(seeds)}; ercs-bench-sensitivity's budget; the default drive. Criterion and gates: "
             "docs/simulation.md, \"Calibration of the scene constants (pre-registered)\".", ""]
    grows, csv_rows, chosen_of, after = [], [], {}, []
    for part, (setting, default, tasks, gate_tasks, step) in PARTS.items():
        paths = [os.path.join(a.dir, f"scores-{part}-{s}.csv") for s in seeds]
        paths = [p for p in paths if os.path.exists(p)]
        if not paths:
            continue
        runs, evals, invalid = load_scores(paths)
        instances = sorted({i for run in runs.values() for i, _ in run},
                           key=lambda s: (TYPES.index(s.split("-")[0]), s))
        motionless = {}
        mpath = os.path.join(a.dir, f"motionless-{part}.csv")
        if os.path.exists(mpath):
            with open(mpath, newline="") as f:
                for row in csv.DictReader(f):
                    motionless.setdefault(row["run"], {})[row["task"]] = float(row["fitness"])
        names = sorted(runs, key=lambda n: value_of(n, default))
        rep_q = {t: quantiles([report[(i, t)] for i in instances]) for t in tasks}
        lines += [f"## {setting}", "",
                  f"{len(names)} values x {len(paths)} seed(s), {len(instances)} instances at "
                  f"{', '.join(tasks)}; today's value {fmt(default)} is `default`.", "",
                  "| run | value | " + " | ".join(f"d {t}" for t in tasks) +
                  " | criterion | quantiles (min / median / max) | invalid | evaluations | gates |",
                  "|---|---|" + "---|" * (len(tasks) + 5)]
        crit, ok = {}, {}
        for name in names:
            d, qs = {}, []
            for t in tasks:
                q = quantiles(instance_scores(runs[name], t, instances))
                rq = rep_q[t]
                d[t] = sum(abs(x - y) for x, y in zip(q, rq)) / 3 / (rq[2] - rq[0]) if q else float("nan")
                qs.append("%s %.2f / %.2f / %.2f" % ((t,) + q) if q else f"{t} -")
            crit[name] = sum(d.values()) / len(d)
            share = invalid[name] / evals[name] if evals[name] else 0.0
            gates = []
            if share > INVALID_GATE:
                gates.append(f"invalid {share:.1%} > 5%")
            m = motionless.get(name, {})
            for t in gate_tasks:
                if t not in m:
                    gates.append(f"motionless {t} not measured")
                elif not FLOOR[0] <= m[t] <= FLOOR[1]:
                    gates.append(f"motionless {t} {m[t]:.3f} outside {FLOOR[0]}-{FLOOR[1]}")
            ok[name] = not gates
            gate_text = "; ".join(gates) or ("pass" + "".join(f" (motionless {t} {m[t]:.3f})" for t in gate_tasks))
            lines.append(f"| {name} | {fmt(value_of(name, default))} | " + " | ".join(f"{d[t]:.3f}" for t in tasks) +
                         f" | **{crit[name]:.3f}** | {'; '.join(qs)} | {share:.2%} | {evals[name]} | {gate_text} |")
            for t in tasks:
                csv_rows.append([part, name, fmt(value_of(name, default)), t, "%.6f" % d[t], "%.6f" % crit[name],
                                 "%.6f" % (share), "pass" if ok[name] else "fail"])
        lines += ["", "Report: " + "; ".join("%s %.2f / %.2f / %.2f" % ((t,) + rep_q[t]) for t in tasks), ""]
        candidates = [n for n in names if ok[n]]
        if not candidates:
            lines += [f"**No value of {setting} passes the gates.**", ""]
            continue
        best = min(candidates, key=lambda n: crit[n])
        v = value_of(best, default)
        chosen_of[part] = v
        note = ""
        if step is not None and best in (names[0], names[-1]) and len(names) > 1:
            nxt = v / step if best == names[0] else v * step
            nxt = float(f"{nxt:.3g}")
            grows.append(f"GROW {part} {fmt(nxt)}")
            note = f" It is an end of the grid: the grid grows to {fmt(nxt)} (same budget)."
        lines += [f"**Chosen: {setting} = {fmt(v)}** (criterion {crit[best]:.3f}; today's {fmt(default)}: "
                  f"{crit['default']:.3f})." + note, ""]
        after.append((part, setting, tasks, names, runs, instances, default))

    # --- after every choice: the instances' order against the report
    lines += ["## Spearman against Tables A.1-A.3 (read after the choices)", ""]
    for part, setting, tasks, names, runs, instances, default in after:
        lines += [f"{setting}:", "", "| run | value | " + " | ".join(tasks) + " |", "|---|---|" + "---|" * len(tasks)]
        for name in names:
            rhos = []
            for t in tasks:
                ours = instance_scores(runs[name], t, instances)
                pairs = [(x, report[(i, t)]) for x, i in zip(ours, instances) if x is not None]
                rhos.append(spearman([p[0] for p in pairs], [p[1] for p in pairs]))
            lines.append(f"| {name} | {fmt(value_of(name, default))} | " + " | ".join(f"{r:+.2f}" for r in rhos) + " |")
        lines.append("")
    with open(os.path.join(a.dir, "calibration.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(a.dir, "calibration.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["part", "run", "value", "task", "d", "criterion", "invalid_share", "gates"])
        w.writerows(csv_rows)
    print("\n".join(lines))
    for g in grows:
        print(g)


if __name__ == "__main__":
    main()
