#!/usr/bin/env python3
"""What replicates say that one run cannot: two checks on a report folder.

  tests/bench/replicate_checks.py docs/results/study-pilot [--single docs/results/paper/scores.csv]
      [--generations G] [--same-as OTHER_REPORT]

1. Convergence per type (from generations.csv): in how many experiments the
   best so far still rose in the last generation, and the median relative
   gain of the best so far from generation G-5 to G-1 (G generations).
2. With --single (scores.csv of a one-run-per-pair sweep of the same
   settings): how many of its scores lie inside the replicates' [min, max]
   and inside the 95% interval of their mean (replicate_stats.csv), and the
   Spearman rank correlation per task of the single runs with the replicate
   means (average ranks for ties).
3. With --same-as (another report of the same seed, settings and
   experiment_seeds = "identity", such as the pilot beside study-30): the
   complete generations both hold for the same (morphology, task, replicate)
   are compared column by column (individuals, evaluated, valid, best, mean
   as written, 12 significant digits); exits 1 if any differs.

4. With --gap A,B (two morphologies, such as snake-1,insect-1): per task and
   budget (replicate_stats.csv) the two means over replicates, the gap A - B
   with its 95% Welch interval (Satterthwaite's degrees of freedom, rounded
   down; optimizer_curves.py's t table, taking the next smaller tabulated
   degrees of freedom, so never too narrow), the ratio B / A, and the share of the smallest budget's gap the largest one closes.

--generations G restricts check 1 to the first G generations (the findings
at a smaller budget of the same runs).

Standard library only; the numbers in docs/study.md ("The pilot's results")
come from it.
"""
import argparse
import collections
import csv
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from report_agreement import spearman  # noqa: E402  (mean ranks for ties)
from optimizer_curves import T95  # noqa: E402  (two-sided 95% t quantiles by degrees of freedom)


def t95_conservative(df):
    return T95[max(k for k in T95 if k <= max(1, df))]


def convergence(folder, generations=None):
    best = collections.defaultdict(dict)
    kind = {}
    with open(os.path.join(folder, "generations.csv")) as f:
        for r in csv.DictReader(f):
            if generations is not None and int(r["generation"]) >= generations:
                continue
            e = int(r["experiment"])
            best[e][int(r["generation"])] = float(r["best"])
            kind[e] = r["morphology"].rsplit("-", 1)[0]
    out = collections.defaultdict(lambda: [0, 0, []])
    for e, by_gen in best.items():
        gens = sorted(by_gen)
        if len(gens) < 6:
            continue
        so_far, m = [], float("-inf")
        for g in gens:
            m = max(m, by_gen[g])
            so_far.append(m)
        o = out[kind[e]]
        o[1] += 1
        o[0] += so_far[-1] > so_far[-2]
        base = so_far[-5]
        o[2].append((so_far[-1] - base) / abs(base) if base else 0.0)
    print("type,experiments,improved_in_last_generation,median_gain_last_5_generations_percent")
    for ty, (improved, n, gains) in out.items():
        print(f"{ty},{n},{improved},{100 * statistics.median(gains):.1f}")


def single_runs(folder, single):
    with open(os.path.join(folder, "replicate_stats.csv")) as f:
        rows = list(csv.DictReader(f))
    last = max(int(r["generations"]) for r in rows)
    stats = {(r["morphology"], r["task_name"]): r for r in rows if int(r["generations"]) == last}
    with open(single) as f:
        runs = list(csv.DictReader(f))
    inside = in_ci = 0
    for r in runs:
        q = stats[(r["morphology"], r["task_name"])]
        s = float(r["score"])
        inside += float(q["min"]) <= s <= float(q["max"])
        in_ci += float(q["ci95_low"]) <= s <= float(q["ci95_high"])
    print(f"single runs inside the replicates' range: {inside} of {len(runs)}; inside the 95% interval of their mean: {in_ci}")
    print("task,spearman_single_vs_replicate_mean")
    for task in dict.fromkeys(r["task_name"] for r in runs):
        a = [float(r["score"]) for r in runs if r["task_name"] == task]
        b = [float(stats[(r["morphology"], task)]["mean"]) for r in runs if r["task_name"] == task]
        print(f"{task},{spearman(a, b):.2f}")


def same_as(folder, other):
    cols = ["individuals", "evaluated", "valid", "best", "mean"]

    def complete(path):
        with open(os.path.join(path, "generations.csv")) as f:
            return {(r["morphology"], r["task_name"], r["replicate"], int(r["generation"])): r
                    for r in csv.DictReader(f) if r["complete"] == "1"}

    mine, theirs = complete(folder), complete(other)
    shared = sorted(set(mine) & set(theirs))
    differ = [k for k in shared if any(mine[k][c] != theirs[k][c] for c in cols)]
    for k in differ[:5]:
        print("differs: %s/%s/%s generation %d: " % k
              + ", ".join(f"{c} {theirs[k][c]} there, {mine[k][c]} here" for c in cols if mine[k][c] != theirs[k][c]))
    pairs = {k[:3] for k in shared}
    print(f"generations shared with {other}: {len(shared)} of {len(pairs)} experiments, "
          f"{len(shared) - len(differ)} identical, {len(differ)} different")
    return not differ


def gap(folder, a, b):
    with open(os.path.join(folder, "replicate_stats.csv")) as f:
        rows = list(csv.DictReader(f))
    budgets = sorted({int(r["generations"]) for r in rows})
    stat = {(int(r["generations"]), r["morphology"], r["task_name"]): r for r in rows}
    print(f"task,generations,{a}_mean,{b}_mean,gap,gap_ci95_low,gap_ci95_high,ratio,share_of_first_gap_closed")
    for task in dict.fromkeys(r["task_name"] for r in rows):
        first = None
        for g in budgets:
            x, y = stat.get((g, a, task)), stat.get((g, b, task))
            if x is None or y is None:
                continue
            d = float(x["mean"]) - float(y["mean"])
            nx, ny = int(x["replicates"]), int(y["replicates"])
            vx, vy = float(x["sd"]) ** 2 / nx, float(y["sd"]) ** 2 / ny
            se = (vx + vy) ** 0.5
            df = (vx + vy) ** 2 / (vx ** 2 / (nx - 1) + vy ** 2 / (ny - 1)) if vx + vy > 0 else 1
            half = t95_conservative(int(df)) * se
            first = d if first is None else first
            closed = f"{1 - d / first:.2f}" if first and g != budgets[0] else ""
            ratio = f"{float(y['mean']) / float(x['mean']):.3f}" if float(x["mean"]) else ""
            print(f"{task},{g},{float(x['mean']):.4g},{float(y['mean']):.4g},{d:.4g},{d - half:.4g},"
                  f"{d + half:.4g},{ratio},{closed}")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", help="a report folder (ercs-query report --out) of a sweep with replicates")
    p.add_argument("--single", help="scores.csv of a one-run-per-pair sweep to set beside it")
    p.add_argument("--generations", type=int, help="check 1 over the first G generations only")
    p.add_argument("--same-as", help="another report folder whose shared generations must be identical")
    p.add_argument("--gap", help="A,B: two morphologies whose gap per task and budget is shown")
    a = p.parse_args()
    for name in ["generations.csv", "replicate_stats.csv"]:
        if not os.path.isfile(os.path.join(a.folder, name)):
            p.error(f"{a.folder}: no {name} (is it an ercs-query report folder?)")
    if a.single and not os.path.isfile(a.single):
        p.error(f"--single {a.single}: no such file")
    if a.same_as and not os.path.isfile(os.path.join(a.same_as, "generations.csv")):
        p.error(f"--same-as {a.same_as}: no generations.csv (is it an ercs-query report folder?)")
    if a.generations is not None and a.generations < 6:
        p.error(f"--generations {a.generations}: check 1 needs at least 6")
    convergence(a.folder, a.generations)
    if a.single:
        single_runs(a.folder, a.single)
    if a.gap:
        if a.gap.count(",") != 1:
            p.error(f"--gap {a.gap}: give two morphologies, A,B")
        gap(a.folder, *a.gap.split(","))
    if a.same_as and not same_as(a.folder, a.same_as):
        sys.exit(1)


if __name__ == "__main__":
    main()
