#!/usr/bin/env python3
"""Best-so-far against evaluations, per optimizer, from a finished sweep.

    tests/bench/optimizer_curves.py DB [--out DIR] [--sweep NAME] [--no-plot]

Reads the ledger read-only (v_individuals). An experiment's individuals are
taken in the order the master proposed them (generation, index); an
*evaluation* is a chromosome the experiment had not evaluated before and whose
result is stored (the elite cache: the GA's elites and any repeated chromosome
cost nothing), so the x axis is simulations actually run. Per (morphology,
task, optimizer), over the replicates: the mean best-so-far with a 95% confidence band (Student t), the
final best, and the figure of merit: the evaluations each optimizer needs to
reach the GA's final best (the mean over the GA's replicates of their best at
the end of the budget). Writes OUT/curves.csv, OUT/summary.csv, OUT/summary.md
and OUT/curves.png (with matplotlib, else gnuplot; not with --no-plot); prints
summary.md.

`ercs-query report` computes the same numbers in C++ (its "Optimizers
compared" section, optimizer_curves.csv and optimizer_summary.csv;
docs/optimizers.md): the report is canonical. This script is an independent
check of it (tests/e2e/report_optimizers_test.sh compares the two) and a quick
plot. Differences: its 95% t quantiles come from the table T95 (3 decimals;
between its rows the next larger one, so slightly wide for 11-14, 16-19, 21-29
and over 30 degrees of freedom, and 1.96 beyond 30) where the report computes
them exactly; a replicate with no valid result yet counts as -inf here and is
left out there.
"""
import argparse
import math
import os
import sqlite3
import statistics
import sys
from collections import defaultdict

# two-sided 95% Student t quantiles, by degrees of freedom
T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228,
       15: 2.131, 20: 2.086, 30: 2.042}


def t95(df):
    if df in T95:
        return T95[df]
    for k in sorted(T95):
        if k >= df:
            return T95[k]
    return 1.96


def mean_ci(values):
    m = statistics.fmean(values)
    if len(values) < 2:
        return m, 0.0
    return m, t95(len(values) - 1) * statistics.stdev(values) / math.sqrt(len(values))


def load(db, sweep):
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    if sweep is None:
        sweep = con.execute("SELECT name FROM sweeps ORDER BY id DESC LIMIT 1").fetchone()[0]
    rows = con.execute(
        "SELECT experiment, morphology, task, replicate, optimizer, generation, \"index\", job_id, fitness, valid "
        "FROM v_individuals WHERE sweep = ? ORDER BY experiment, generation, \"index\"", (sweep,)).fetchall()
    tasks = {0: "level", 1: "rotation", 2: "slippery", 3: "weighted", 4: "unlevel", 5: "rough"}
    runs = {}  # experiment -> dict
    for e, morph, task, rep, opt, gen, idx, job, fit, valid in rows:
        r = runs.setdefault(e, {"morphology": morph, "task": tasks.get(task, str(task)), "replicate": rep,
                                "optimizer": opt, "seen": set(), "curve": [], "best": -math.inf,
                                "individuals": 0})
        r["individuals"] += 1
        if job in r["seen"] or fit is None:  # a repeat, or no result stored yet
            continue
        r["seen"].add(job)
        if fit is not None and valid:
            r["best"] = max(r["best"], fit)
        r["curve"].append(r["best"])  # best after len(curve) evaluations
    return sweep, runs


def best_at(curve, n):
    """Best after n evaluations (the final best if the run used fewer)."""
    if not curve:
        return -math.inf
    return curve[min(n, len(curve)) - 1]


def evals_to_reach(curve, target):
    for i, b in enumerate(curve):
        if b >= target:
            return i + 1
    return None


def plot_with_gnuplot(out, groups, optimizers):
    """curves.png from curves.csv: one panel per (morphology, task), mean and 95% band."""
    import shutil
    import subprocess
    if shutil.which("gnuplot") is None:
        print("(neither matplotlib nor gnuplot installed: no plot)")
        return
    keys = sorted(groups)
    data = os.path.join(out, "curves.csv")
    script = [f'set terminal pngcairo size {420 * 2},{300 * ((len(keys) + 1) // 2)} font "sans,8"',
              f'set output "{os.path.join(out, "curves.png")}"', "set datafile separator ','",
              f"set multiplot layout {(len(keys) + 1) // 2},2", "set xlabel 'evaluations'",
              "set ylabel 'best so far'", "set key bottom right"]
    for morph, task in keys:
        script.append(f"set title '{morph} / {task}'")
        plots = []
        for k, opt in enumerate(optimizers):
            sel = f'(strcol(1) eq "{morph}" && strcol(2) eq "{task}" && strcol(3) eq "{opt}")'
            plots.append(f"'{data}' every ::1 using ({sel} ? $4 : NaN):($6-$7):($6+$7) with filledcurves "
                         f"fs transparent solid 0.2 lc {k + 1} notitle")
            plots.append(f"'{data}' every ::1 using ({sel} ? $4 : NaN):6 with lines lc {k + 1} title '{opt}'")
        script.append("plot " + ", ".join(plots))
    script.append("unset multiplot")
    result = subprocess.run(["gnuplot"], input="\n".join(script) + "\n", text=True, capture_output=True)
    if result.returncode != 0:
        print(f"(gnuplot failed: {result.stderr.strip()[:200]})")
    else:
        print(f"wrote {os.path.join(out, 'curves.png')}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("db")
    ap.add_argument("--out", default=".")
    ap.add_argument("--sweep")
    ap.add_argument("--points", type=int, default=6, help="checkpoints in the summary table")
    ap.add_argument("--no-plot", action="store_true", help="write no curves.png")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    sweep, runs = load(args.db, args.sweep)
    if not runs:
        sys.exit(f"no individuals in sweep {sweep}")
    groups = defaultdict(list)  # (morph, task) -> optimizer -> runs
    for r in runs.values():
        groups[(r["morphology"], r["task"])].append(r)
    optimizers = []
    for r in runs.values():
        if r["optimizer"] not in optimizers:
            optimizers.append(r["optimizer"])
    order = ["ga", "ga-spine", "cmaes", "sep-cmaes"]
    optimizers.sort(key=lambda o: order.index(o) if o in order else len(order))
    max_evals = max(len(r["curve"]) for r in runs.values())

    # curves.csv: mean and CI half-width of best-so-far at every evaluation count
    with open(os.path.join(args.out, "curves.csv"), "w") as f:
        f.write("morphology,task,optimizer,evaluations,replicates,mean_best,ci95\n")
        for (morph, task), rs in sorted(groups.items()):
            for opt in optimizers:
                mine = [r for r in rs if r["optimizer"] == opt]
                if not mine:
                    continue
                longest = max(len(r["curve"]) for r in mine)
                for n in range(1, longest + 1):
                    m, ci = mean_ci([best_at(r["curve"], n) for r in mine])
                    f.write(f"{morph},{task},{opt},{n},{len(mine)},{m:.9g},{ci:.9g}\n")

    step = max(1, max_evals // args.points)
    checkpoints = sorted({min(max_evals, step * k) for k in range(1, args.points + 1)})
    lines = [f"Sweep `{sweep}`: {len(runs)} experiments; best-so-far (mean ± 95% CI over replicates) "
             f"after N evaluations (distinct chromosomes simulated).", ""]
    header = "| instance | task | optimizer | reps | evals used | " + " | ".join(f"N={n}" for n in checkpoints) + \
             " | final best | reach GA's final best: runs | median evals | vs GA |"
    lines += [header, "|" + "---|" * (header.count("|") - 1)]
    ratios = defaultdict(list)
    csv_rows = ["morphology,task,optimizer,replicates,evaluations,final_best,reached,evaluations_to_reach,ratio_to_ga,"
                "art,art_ratio_to_ga"]
    for (morph, task), rs in sorted(groups.items()):
        ga_runs = [r for r in rs if r["optimizer"] == "ga"]
        target = statistics.fmean(r["best"] for r in ga_runs) if ga_runs else None
        ga_median = ga_art = None
        for opt in optimizers:
            mine = [r for r in rs if r["optimizer"] == opt]
            if not mine:
                continue
            cells = []
            for n in checkpoints:
                m, ci = mean_ci([best_at(r["curve"], n) for r in mine])
                cells.append(f"{m:.3g} ± {ci:.2g}")
            fm, fci = mean_ci([r["best"] for r in mine])
            used = statistics.fmean(len(r["curve"]) for r in mine)
            reach = "-"
            med = "-"
            ratio = "-"
            art = art_ratio = ""
            if target is not None:
                to_reach = [(r, evals_to_reach(r["curve"], target)) for r in mine]
                hits = [x for _, x in to_reach if x is not None]
                if hits:
                    # average runtime (COCO's aRT): every run's evaluations, to its hit or all it used, over the hits
                    art_v = sum(len(r["curve"]) if x is None else x for r, x in to_reach) / len(hits)
                    art = f"{art_v:.9g}"
                    if opt == "ga":
                        ga_art = art_v
                    if ga_art:
                        art_ratio = f"{art_v / ga_art:.9g}"
                reach = f"{len(hits)}/{len(mine)}"
                if hits:
                    med_v = statistics.median(hits)
                    med = f"{med_v:.0f}"
                    if opt == "ga":
                        ga_median = med_v
                    if ga_median:
                        ratio = f"{med_v / ga_median:.2f}"
                        ratios[opt].append(med_v / ga_median)
            lines.append(f"| {morph} | {task} | {opt} | {len(mine)} | {used:.0f} | " + " | ".join(cells) +
                         f" | {fm:.4g} ± {fci:.2g} | {reach} | {med} | {ratio} |")
            reached = reach.split("/")[0] if target is not None else ""
            csv_rows.append(f"{morph},{task},{opt},{len(mine)},{used:.9g},{fm:.9g},{reached},"
                            f"{'' if med == '-' else f'{med_v:.9g}'},{'' if ratio == '-' else f'{med_v / ga_median:.9g}'},"
                            f"{art},{art_ratio}")
    lines += ["", "Target: the mean over the GA's replicates of their final best. `runs`: replicates that reach it "
              "within the budget; `median evals`: over those runs; `vs GA`: that median over the GA's own."]
    summary = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(summary)
    with open(os.path.join(args.out, "summary.csv"), "w") as f:
        f.write("\n".join(csv_rows) + "\n")
    print(summary)
    if args.no_plot:
        return

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        plot_with_gnuplot(args.out, groups, optimizers)
        return
    keys = sorted(groups)
    cols = len({t for _, t in keys})
    morphs = sorted({m for m, _ in keys})
    task_list = sorted({t for _, t in keys})
    fig, axes = plt.subplots(len(morphs), cols, figsize=(4.2 * cols, 3.0 * len(morphs)), squeeze=False)
    for (morph, task), rs in groups.items():
        ax = axes[morphs.index(morph)][task_list.index(task)]
        for opt in optimizers:
            mine = [r for r in rs if r["optimizer"] == opt]
            if not mine:
                continue
            longest = max(len(r["curve"]) for r in mine)
            xs = list(range(1, longest + 1))
            stats = [mean_ci([best_at(r["curve"], n) for r in mine]) for n in xs]
            ms = [m for m, _ in stats]
            ax.plot(xs, ms, label=opt)
            ax.fill_between(xs, [m - c for m, c in stats], [m + c for m, c in stats], alpha=0.2)
        ax.set_title(f"{morph} / {task}", fontsize=9)
        ax.set_xlabel("evaluations", fontsize=8)
        ax.set_ylabel("best so far", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "curves.png"), dpi=90)
    print(f"wrote {os.path.join(args.out, 'curves.png')}")


if __name__ == "__main__":
    main()
