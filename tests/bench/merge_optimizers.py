#!/usr/bin/env python3
"""Joins the optimizer comparison of sweeps run in parts into one.

    tests/bench/merge_optimizers.py REPORT_DIR... --out DIR [--types snake,insect]

A comparison too long for one session runs as parts, each a sweep of its own
over some of the tasks (deploy/sweeps/optimizers-500-*.toml split
optimizers.toml by tasks). Their experiments are seeded by identity, so each
is the whole file's experiment of the same (morphology, task, replicate,
optimizer), and every row of a part's optimizer_summary.csv and
optimizer_curves.csv (one per pair, one per pair and evaluation count) is the
whole file's row: this script concatenates them in the whole report's order
(morphologies as first listed, then tasks, then optimizers as first listed)
and recomputes what spans pairs. tests/e2e/optimizer_chunks_test.sh checks
that the result equals the whole file's report byte for byte.

Writes DIR/optimizer_summary.csv, DIR/optimizer_curves.csv and DIR/summary.md
(printed too): per optimizer, on how many pairs it needed at most half of the
GA's evaluations (ratio_to_ga <= 0.5, issue 17's hypothesis; and by the
average runtime, art_ratio_to_ga <= 0.5) and on how many it reached the GA's
final best at all, as the report's page counts them; and
per task the gap between the two types of --types (default snake and
insect: the short and the long genome) in final best, under each optimizer,
and the share of the GA's gap that optimizer closes; per optimizer its ratio
to the GA's evaluations for every pair; the pairs where its final best is
above and below the GA's, with a sign test; and every pair's row in markdown. A part that covers a
pair another part covers too is an error (the parts must split the tasks).
"""
import argparse
import csv
import io
import math
import os
import sys

HYPOTHESIS_RATIO = 0.5  # db/report_optimizers.cc kHypothesisRatio
BASELINE = "ga"


def sign_test(above, below):
    """Two-sided exact binomial p of `above` against `below` under p = 1/2."""
    n = above + below
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(above, below) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def median(v):
    v = sorted(v)
    return (v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        sys.exit(f"merge_optimizers.py: {path} is empty")
    return rows[0], rows[1:]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reports", nargs="+", help="report folders (ercs-query report --out)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--types", default="snake,insect", help="the two types whose gap is measured, short genome first")
    a = ap.parse_args()
    short_type, long_type = a.types.split(",")

    tables = {}
    for name in ("optimizer_summary.csv", "optimizer_curves.csv"):
        header, rows, seen = None, [], {}
        for k, d in enumerate(a.reports):
            path = os.path.join(d, name)
            if not os.path.exists(path):
                sys.exit(f"merge_optimizers.py: {path} not found (is {d} a report of a sweep with an optimizers axis?)")
            h, r = read_csv(path)
            if header is None:
                header = h
            elif h != header:
                sys.exit(f"merge_optimizers.py: {path} has columns {h}, {a.reports[0]} has {header}")
            for row in r:
                pair = (row[0], row[2])
                if name == "optimizer_summary.csv" and seen.setdefault(pair, k) != k:
                    sys.exit(f"merge_optimizers.py: {row[0]} at {row[3]} is in both {a.reports[seen[pair]]} and {d}")
                rows.append(row)
        tables[name] = (header, rows)

    # the whole report's order: morphologies as first listed, tasks, optimizers as first listed
    header, summary = tables["optimizer_summary.csv"]
    morph_order, opt_order = {}, {}
    for row in summary:
        morph_order.setdefault(row[0], len(morph_order))
        opt_order.setdefault(row[4], len(opt_order))

    # curves rows also ascend in their evaluation count (column 5)
    def order(row, name):
        key = (morph_order[row[0]], int(row[2]), opt_order[row[4]])
        return key + ((int(row[5]),) if name == "optimizer_curves.csv" else ())

    os.makedirs(a.out, exist_ok=True)
    for name, (h, rows) in tables.items():
        rows = sorted(rows, key=lambda r: order(r, name))
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(h)
        w.writerows(rows)
        with open(os.path.join(a.out, name), "w") as f:
            f.write(buf.getvalue())
        tables[name] = (h, rows)

    col = {c: i for i, c in enumerate(header)}
    summary = tables["optimizer_summary.csv"][1]
    out = []
    optimizers = sorted(opt_order, key=opt_order.get)
    pairs = sorted({(r[0], int(r[2])) for r in summary}, key=lambda p: (morph_order[p[0]], p[1]))
    out.append(f"{len(pairs)} (morphology, task) pairs from {len(a.reports)} report(s): "
               + ", ".join(a.reports) + "\n")
    out.append("| optimizer | pairs with a GA target | reached the GA's final best | at most half the GA's evaluations "
               "| at most half the GA's average runtime |")
    out.append("|---|---|---|---|---|")
    for opt in optimizers:
        if opt == BASELINE:
            continue
        rows = [r for r in summary if r[col["optimizer"]] == opt and r[col["ga_final_best"]] != ""]
        reached = [r for r in rows if r[col["ratio_to_ga"]] != ""]
        half = [r for r in reached if float(r[col["ratio_to_ga"]]) <= HYPOTHESIS_RATIO]
        art_half = [r for r in rows if r[col["art_ratio_to_ga"]] != ""
                    and float(r[col["art_ratio_to_ga"]]) <= HYPOTHESIS_RATIO]
        out.append(f"| {opt} | {len(rows)} | {len(reached)} | {len(half)} | {len(art_half)} |")

    # the gap between the short- and the long-genome type, per task
    best = {}
    tasks = {}
    for r in summary:
        if r[col["final_best"]] == "":
            continue
        best.setdefault((r[col["type"]], int(r[col["task"]]), r[col["optimizer"]]), []).append(float(r[col["final_best"]]))
        tasks[int(r[col["task"]])] = r[col["task_name"]]
    out.append("")
    out.append(f"Final best, {short_type} minus {long_type} (mean over each type's instances), and the share of the "
               "GA's gap each optimizer closes (1 - its gap / the GA's):\n")
    out.append("| task | " + " | ".join(f"{o} gap" for o in optimizers) + " | "
               + " | ".join(f"{o} closes" for o in optimizers if o != BASELINE) + " |")
    out.append("|---|" + "---|" * (2 * len(optimizers) - 1))

    def mean(v):
        return sum(v) / len(v)

    for t in sorted(tasks):
        gaps = {}
        for o in optimizers:
            s, l = best.get((short_type, t, o)), best.get((long_type, t, o))
            gaps[o] = mean(s) - mean(l) if s and l else None
        cells = [f"{gaps[o]:.4g}" if gaps[o] is not None else "-" for o in optimizers]
        closes = []
        for o in optimizers:
            if o == BASELINE:
                continue
            g, base = gaps[o], gaps.get(BASELINE)
            closes.append(f"{1 - g / base:.2f}" if g is not None and base else "-")
        out.append(f"| {tasks[t]} | " + " | ".join(cells) + " | " + " | ".join(closes) + " |")

    # the figure of merit per pair: evaluations to reach the GA's final best, over the GA's own
    morphs = sorted({r[0] for r in summary}, key=morph_order.get)
    row_of = {(r[0], int(r[2]), r[col["optimizer"]]): r for r in summary}
    for opt in optimizers:
        if opt == BASELINE:
            continue
        out.append("")
        out.append(f"{opt}: evaluations to reach the GA's final best over the GA's own, as the median over the "
                   "replicates that reach it / as the average runtime (aRT: every replicate's evaluations, to its "
                   "hit or all it used, over the hits); - when no replicate reaches it:\n")
        out.append("| task | " + " | ".join(morphs) + " |")
        out.append("|---|" + "---|" * len(morphs))
        for t in sorted(tasks):
            cells = []
            for m in morphs:
                r = row_of.get((m, t, opt))
                cells.append(" / ".join(f"{float(r[col[c]]):.2f}" if r and r[col[c]] != "" else "-"
                                        for c in ("ratio_to_ga", "art_ratio_to_ga")))
            out.append(f"| {tasks[t]} | " + " | ".join(cells) + " |")

    # final best against the GA's: pairs above and below, and the two-sided sign test (ties left out)
    out.append("")
    out.append("Final best against the GA's, pairs above and below it and the two-sided sign test "
               "(exact binomial, ties left out), per body and over all:\n")
    out.append("| optimizer | body | above the GA | below | sign test p | median change |")
    out.append("|---|---|---|---|---|---|")
    ga_best = {(r[0], int(r[2])): float(r[col["final_best"]]) for r in summary
               if r[col["optimizer"]] == BASELINE and r[col["final_best"]] != ""}
    for opt in optimizers:
        if opt == BASELINE:
            continue
        for body in morphs + ["all"]:
            changes = [float(r[col["final_best"]]) / ga_best[(r[0], int(r[2]))] - 1 for r in summary
                       if r[col["optimizer"]] == opt and (body == "all" or r[0] == body) and r[col["final_best"]] != ""
                       and ga_best.get((r[0], int(r[2])))]
            if not changes:
                continue
            above, below = sum(c > 0 for c in changes), sum(c < 0 for c in changes)
            out.append(f"| {opt} | {body} | {above} | {below} | {sign_test(above, below):.3g} | "
                       f"{100 * median(changes):+.0f}% |")

    # every pair and optimizer
    out.append("")
    out.append("Per pair: distinct evaluations used (mean), final best (mean and 95% t interval over the replicates), "
               "replicates that reach the GA's final best, their median evaluations to reach it, and that over the "
               "GA's:\n")
    out.append("| morphology | task | optimizer | evals used | final best | reach | median evals | vs GA | aRT | "
               "aRT vs GA |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")

    def num(v, fmt):
        return format(float(v), fmt) if v != "" else "-"

    previous = None
    for r in summary:
        pair = (r[0], r[col["task_name"]])
        first = pair != previous
        previous = pair
        ci = (f" [{num(r[col['final_best_ci95_low']], '.4g')}, {num(r[col['final_best_ci95_high']], '.4g')}]"
              if r[col["final_best_ci95_low"]] != "" else "")
        out.append(f"| {r[0] if first else ''} | {r[col['task_name']] if first else ''} | {r[col['optimizer']]} | "
                   f"{num(r[col['evaluations']], '.0f')} | {num(r[col['final_best']], '.4g')}{ci} | "
                   f"{r[col['reached']] or 0}/{r[col['replicates']]} | {num(r[col['evaluations_to_reach']], 'g')} | "
                   f"{num(r[col['ratio_to_ga']], '.2f')} | {num(r[col['art']], '.0f')} | "
                   f"{num(r[col['art_ratio_to_ga']], '.2f')} |")
    text = "\n".join(out) + "\n"
    with open(os.path.join(a.out, "summary.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
