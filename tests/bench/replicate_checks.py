#!/usr/bin/env python3
"""What replicates say that one run cannot: two checks on a report folder.

  tests/bench/replicate_checks.py docs/results/study-pilot [--single docs/results/scores.csv]

1. Convergence per type (from generations.csv): in how many experiments the
   best so far still rose in the last generation, and the median relative
   gain of the best so far from generation G-5 to G-1 (G generations).
2. With --single (scores.csv of a one-run-per-pair sweep of the same
   settings): how many of its scores lie inside the replicates' [min, max]
   and inside the 95% interval of their mean (replicate_stats.csv), and the
   Spearman rank correlation per task of the single runs with the replicate
   means (average ranks for ties).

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


def convergence(folder):
    best = collections.defaultdict(dict)
    kind = {}
    with open(os.path.join(folder, "generations.csv")) as f:
        for r in csv.DictReader(f):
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


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", help="a report folder (ercs-query report --out) of a sweep with replicates")
    p.add_argument("--single", help="scores.csv of a one-run-per-pair sweep to set beside it")
    a = p.parse_args()
    for name in ["generations.csv", "replicate_stats.csv"]:
        if not os.path.isfile(os.path.join(a.folder, name)):
            p.error(f"{a.folder}: no {name} (is it an ercs-query report folder?)")
    if a.single and not os.path.isfile(a.single):
        p.error(f"--single {a.single}: no such file")
    convergence(a.folder)
    if a.single:
        single_runs(a.folder, a.single)


if __name__ == "__main__":
    main()
