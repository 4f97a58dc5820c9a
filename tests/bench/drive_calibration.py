#!/usr/bin/env python3
"""The drive ratio's calibration and agreement curve (docs/simulation.md, "Drive").

  tests/bench/drive_calibration.py SCORES.csv [SCORES.csv ...] --out DIR
      [--report tables-A1-A3.csv] [--motionless motionless.csv]

SCORES.csv are ercs-bench-sensitivity --scores files (one per GA seed); runs
named "spring-R" are the grid, "default" the servo. Writes to DIR:
  calibration.md      the pre-registered criterion's L(R) per task, the gates,
                      the choice; then the agreement curve (Spearman per task
                      and type means against Tables A.1-A.3) per R and servo
  calibration.csv     one row per run and task: quantiles, d_t, rho, type means
  agreement.dat/.gp   the agreement curve for gnuplot (agreement.svg if gnuplot
                      is there)
The criterion part reads nothing but the score quantiles; the ranking is read
only after the choice is printed.
"""
import argparse
import csv
import math
import os
import shutil
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_agreement import load, normalise, spearman  # noqa: E402

TASKS = ["level", "rotation", "slippery", "weighted", "unlevel", "rough"]
CRITERION_TASKS = ["level", "rotation", "slippery", "weighted", "rough"]
TYPES = ["snake", "starfish", "insect"]
INVALID_GATE = 0.05
FLOOR = (0.35, 0.6)


def load_scores(paths):
    # runs[name][(instance, task)] -> list of best scores over seeds
    runs, evals, invalid = {}, {}, {}
    for path in paths:
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                name = row["run"]
                key = (row["instance"], row["task"])
                best = float(row["best"]) if row["best"] else None
                runs.setdefault(name, {}).setdefault(key, []).append(best)
                evals[name] = evals.get(name, 0) + int(row["evaluations"])
                invalid[name] = invalid.get(name, 0) + int(row.get("invalid") or 0)
    return runs, evals, invalid


def instance_scores(run, task, instances):
    out = []
    for inst in instances:
        vals = [v for v in run.get((inst, task), []) if v is not None]
        out.append(statistics.median(vals) if vals else None)
    return out


def quantiles(values):
    v = [x for x in values if x is not None]
    return (min(v), statistics.median(v), max(v)) if v else None


def ratio_of(name):
    return float(name.split("-", 1)[1]) if name.startswith("spring-") else None


def type_means(scores, instances):
    norm = normalise(scores)
    means = {}
    for t in TYPES:
        vals = [n for n, inst in zip(norm, instances) if inst.startswith(t)]
        means[t] = sum(vals) / len(vals) if vals else float("nan")
    return means


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scores", nargs="+")
    ap.add_argument("--out", required=True)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--report", default=os.path.join(here, "..", "..", "docs", "results", "report", "tables-A1-A3.csv"))
    ap.add_argument("--motionless", help="CSV drive_ratio,task,fitness of a motionless snake-1")
    a = ap.parse_args()
    runs, evals, invalid = load_scores(a.scores)
    report = load(a.report, "score")
    instances = sorted({inst for run in runs.values() for inst, _ in run}, key=lambda s: (TYPES.index(s.split("-")[0]), s))
    grid = sorted((n for n in runs if ratio_of(n) is not None), key=ratio_of)
    names = grid + (["default"] if "default" in runs else [])
    os.makedirs(a.out, exist_ok=True)
    seeds = len(a.scores)

    motionless = {}
    if a.motionless:
        with open(a.motionless, newline="") as f:
            for row in csv.DictReader(f):
                motionless.setdefault(row["drive_ratio"], {})[row["task"]] = float(row["fitness"])

    rep_q = {t: quantiles([report[(i, t)] for i in instances]) for t in TASKS}
    lines = ["# Drive ratio calibration", "",
             f"{len(grid)} spring ratios and the servo, {seeds} GA seeds each, {len(instances)} instances x "
             f"{len(TASKS)} tasks (ercs-bench-sensitivity's budget). Criterion and gates: docs/simulation.md, "
             "\"Calibration of the drive ratio (pre-registered)\".", "",
             "## The criterion", "",
             "| run | R | " + " | ".join(f"d {t}" for t in CRITERION_TASKS) + " | L | invalid | evaluations | gates |",
             "|---|---|" + "---|" * (len(CRITERION_TASKS) + 4)]
    rows = []
    L = {}
    gate_ok = {}
    for name in names:
        run = runs[name]
        d = {}
        for t in TASKS:
            q = quantiles(instance_scores(run, t, instances))
            rq = rep_q[t]
            spread = rq[2] - rq[0]
            d[t] = sum(abs(x - y) for x, y in zip(q, rq)) / 3 / spread if q else float("nan")
        L[name] = sum(d[t] for t in CRITERION_TASKS) / len(CRITERION_TASKS)
        share = invalid[name] / evals[name] if evals[name] else 0
        gates = []
        if share > INVALID_GATE:
            gates.append(f"invalid {share:.1%} > 5%")
        r = ratio_of(name)
        m = motionless.get("servo" if r is None else name.split("-", 1)[1])
        if m:
            for t in ("level", "weighted"):
                if t in m and not (FLOOR[0] <= m[t] <= FLOOR[1]):
                    gates.append(f"motionless {t} {m[t]:.3f}")
        elif a.motionless:
            gates.append("motionless not measured")
        gate_ok[name] = not gates
        lines.append(f"| {name} | {DriveRatio(name)} | " + " | ".join(f"{d[t]:.3f}" for t in CRITERION_TASKS) +
                     f" | **{L[name]:.3f}** | {share:.2%} | {evals[name]} | {'; '.join(gates) or 'pass'} |")
        rows.append((name, d))
    candidates = [n for n in grid if gate_ok[n]]
    chosen = min(candidates, key=lambda n: L[n]) if candidates else None
    lines += [""]
    if chosen is None:
        lines.append("**No grid value passes the gates.**")
    else:
        at_end = chosen in (grid[0], grid[-1])
        lines.append(f"**Chosen: R = {ratio_of(chosen):g}** (L = {L[chosen]:.3f}; servo L = "
                     f"{L.get('default', float('nan')):.3f})." +
                     (" It is an end of the grid: by the criterion the grid must grow that way." if at_end else ""))
    lines += ["", "Quantiles (min / median / max over the 12 instances, each the median over seeds) against the "
              "report's:", "", "| run | " + " | ".join(CRITERION_TASKS) + " |", "|---|" + "---|" * len(CRITERION_TASKS),
              "| report | " + " | ".join("%.2f / %.2f / %.2f" % rep_q[t] for t in CRITERION_TASKS) + " |"]
    for name in names:
        lines.append(f"| {name} | " + " | ".join(
            "%.2f / %.2f / %.2f" % quantiles(instance_scores(runs[name], t, instances)) for t in CRITERION_TASKS) + " |")

    # --- after the choice: the ranking, the out-of-sample test
    lines += ["", "## The agreement curve (read after the choice)", "",
              "Spearman rho of the 12 instances' scores against Tables A.1-A.3, per task, and the mean normalised "
              "score per type (eq. 4.1) over all six tasks (report: " +
              " / ".join(f"{type_means_all(report, instances)[t]:.3f}" for t in TYPES) + ", snake / starfish / insect).",
              "", "| run | R | " + " | ".join(TASKS) + " | mean rho | snake | starfish | insect | best type |",
              "|---|---|" + "---|" * (len(TASKS) + 5)]
    csv_rows = []
    servo_mean = None
    dat = ["# R rho_level rho_rotation rho_slippery rho_weighted rho_unlevel rho_rough mean_rho snake starfish insect"]
    for name in names:
        run = runs[name]
        rhos = {}
        per_task_means = {tt: 0.0 for tt in TYPES}
        for t in TASKS:
            ours = instance_scores(run, t, instances)
            theirs = [report[(i, t)] for i in instances]
            pairs = [(x, y) for x, y in zip(ours, theirs) if x is not None]
            rhos[t] = spearman([p[0] for p in pairs], [p[1] for p in pairs])
            tm = type_means([x if x is not None else min(p[0] for p in pairs) for x in ours], instances)
            for tt in TYPES:
                per_task_means[tt] += tm[tt] / len(TASKS)
        mean_rho = sum(rhos.values()) / len(TASKS)
        best = max(TYPES, key=lambda tt: per_task_means[tt])
        lines.append(f"| {name} | {DriveRatio(name)} | " + " | ".join(f"{rhos[t]:+.2f}" for t in TASKS) +
                     f" | {mean_rho:+.2f} | " + " | ".join(f"{per_task_means[tt]:.3f}" for tt in TYPES) +
                     f" | {best} |")
        d = dict(rows)[name]
        for t in TASKS:
            q = quantiles(instance_scores(run, t, instances))
            csv_rows.append([name, DriveRatio(name), t, *("%.6g" % x for x in q), "%.6g" % d[t], "%.4f" % rhos[t]])
        r = ratio_of(name)
        if r is None:
            servo_mean = mean_rho
        if r is not None:
            dat.append(" ".join([f"{r:g}"] + [f"{rhos[t]:.4f}" for t in TASKS] + [f"{mean_rho:.4f}"] +
                                [f"{per_task_means[tt]:.4f}" for tt in TYPES]))
    if "default" in runs:
        lines += ["", "`default` is the servo (drive ratio 0.906)."]
    with open(os.path.join(a.out, "calibration.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(a.out, "calibration.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "drive_ratio", "task", "q_min", "q_median", "q_max", "d", "rho"])
        w.writerows(csv_rows)
    with open(os.path.join(a.out, "agreement.dat"), "w") as f:
        f.write("\n".join(dat) + "\n")
    servo_rho = None
    if "default" in runs:
        servo_rho = [r for r in csv_rows if r[0] == "default"]
    gp = ["set terminal svg size 900,420 font 'sans,12'", "set output 'agreement.svg'", "set logscale x",
          "set xlabel 'drive ratio R (spring torque at full amplitude / head gravity torque)'",
          "set ylabel 'Spearman rho against Tables A.1-A.3'", "set yrange [-1:1]", "set key outside right",
          "set grid"]
    if chosen is not None:
        gp.append(f"set arrow from {ratio_of(chosen):g}, graph 0 to {ratio_of(chosen):g}, graph 1 nohead dt 2 lc rgb '#444444'")
        gp.append(f"set label 'chosen R = {ratio_of(chosen):g}' at {ratio_of(chosen):g}, graph 0.95 offset 0.5,0")
    gp.append("set arrow from 0.906, graph 0 to 0.906, graph 1 nohead dt 3 lc rgb '#aa0000'")
    gp.append("set label 'servo (0.906)' at 0.906, graph 0.05 offset 0.5,0 tc rgb '#aa0000'")
    plots = [f"'agreement.dat' using 1:{i + 2} with linespoints title '{t}'" for i, t in enumerate(TASKS)]
    plots.append("'agreement.dat' using 1:8 with linespoints lw 3 lc rgb 'black' title 'mean'")
    if servo_mean is not None:
        plots.append(f"'+' using (0.906):({servo_mean:.4f}) every ::0::0 with points pt 7 ps 2 lc rgb '#aa0000' "
                     "title 'servo, mean'")
    gp.append("plot " + ", ".join(plots))
    with open(os.path.join(a.out, "agreement.gp"), "w") as f:
        f.write("\n".join(gp) + "\n")
    if shutil.which("gnuplot"):
        subprocess.run(["gnuplot", "agreement.gp"], cwd=a.out, check=False)
    print("\n".join(lines))


def DriveRatio(name):
    r = ratio_of(name)
    return "0.906 (servo)" if r is None else f"{r:g}"


def type_means_all(report, instances):
    out = {t: 0.0 for t in TYPES}
    for task in TASKS:
        tm = type_means([report[(i, task)] for i in instances], instances)
        for t in TYPES:
            out[t] += tm[t] / len(TASKS)
    return out


if __name__ == "__main__":
    main()
