#!/usr/bin/env python3
"""The body search's finding from body_finding.sh's folder OUT.

  tests/bench/body_finding.py OUT

Reads OUT/searches.txt (task, replicate, search, champion), OUT/bodies-*.json
(ercs-query bodies --json of each search), OUT/raw/SEARCH.gK.json (ercs-query
best --json of each outer generation's sweep) and OUT/fresh-TASK.json
(ercs-query best --json of the out-of-sample sweep), and writes

  OUT/champions.csv   per search: the champion against the best hand-drawn
                      body over the fresh replicates (means, difference,
                      Welch 95% interval, ratio)
  OUT/traits.csv      per search: generation 0's and the last generation's
                      mean parts, spines and mirror symmetry
  OUT/generations.csv per search and outer generation: the best and mean
                      raw inner-search score of the generation's bodies
  OUT/summary.md      the finding per task and over all searches

The rules are docs/study.md's "Evolved bodies (pre-registered)". Standard
library only; t quantiles from optimizer_curves.py's table, taking the next
smaller tabulated degrees of freedom (never too narrow).
"""
import collections
import csv
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from optimizer_curves import T95  # noqa: E402

BUILTINS = [f"{t}-{i}" for t in ("snake", "starfish", "insect") for i in range(4)]
TRAITS = ("parts", "spines", "symmetry")


def t95(df):
    return T95[max(k for k in T95 if k <= max(1, int(df)))]


def mean_ci(xs):
    """Mean and the 95% t half-width over xs (None when fewer than 2)."""
    m = statistics.fmean(xs)
    if len(xs) < 2:
        return m, None
    return m, t95(len(xs) - 1) * statistics.stdev(xs) / len(xs) ** 0.5


def welch(a, b):
    """a - b, its 95% Welch half-width (Satterthwaite's df)."""
    d = statistics.fmean(a) - statistics.fmean(b)
    va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
    if va + vb == 0:
        return d, 0.0
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    return d, t95(df) * (va + vb) ** 0.5


def fmt(x, digits=4):
    return "" if x is None else f"{x:.{digits}g}"


def interval(m, h):
    return f"{m:.3g}" if h is None else f"{m:.3g} [{m - h:.3g}, {m + h:.3g}]"


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: body_finding.py OUT")
    out = sys.argv[1]
    searches = []
    with open(os.path.join(out, "searches.txt")) as f:
        for line in f:
            if line.strip():
                task, rep, name, champion = line.split()
                searches.append((task, int(rep), name, champion))
    if not searches:
        sys.exit(f"body_finding.py: {out}/searches.txt names no search")

    # Fresh replicates: morphology name -> best fitness per replicate, per task.
    fresh = {}
    for task in dict.fromkeys(s[0] for s in searches):
        path = os.path.join(out, f"fresh-{task}.json")
        rows = json.load(open(path))
        scores = collections.defaultdict(list)
        for r in rows:
            if not r["valid"]:
                sys.exit(f"body_finding.py: {path}: {r['morphology']} replicate {r['replicate']} has no valid best")
            # a champion is named by its file's path: OUT/champions/BODY.ercs
            body = os.path.basename(r["morphology"])
            scores[body[:-5] if body.endswith(".ercs") else body].append(r["fitness"])
        fresh[task] = scores
        missing = [b for b in BUILTINS if b not in scores]
        if missing:
            sys.exit(f"body_finding.py: {path}: no fresh scores for {', '.join(missing)}")

    best_hand = {}
    for task, scores in fresh.items():
        best_hand[task] = max(BUILTINS, key=lambda b: (statistics.fmean(scores[b]), b))

    champ_rows, trait_rows, gen_rows = [], [], []
    for task, rep, name, champion in searches:
        scores = fresh[task]
        if champion not in scores:
            sys.exit(f"body_finding.py: fresh-{task}.json has no scores for {name}'s champion {champion}")
        hand = best_hand[task]
        d, h = welch(scores[champion], scores[hand])
        champ_rows.append({
            "task": task, "replicate": rep, "search": name, "champion": champion,
            "champion_mean": statistics.fmean(scores[champion]), "best_hand_drawn": hand,
            "hand_drawn_mean": statistics.fmean(scores[hand]), "difference": d,
            "ci95_low": d - h, "ci95_high": d + h, "fresh_replicates": len(scores[champion]),
        })
        bodies = json.load(open(os.path.join(out, f"bodies-{name}.json")))
        by_gen = collections.defaultdict(list)
        for b in bodies:
            by_gen[b["generation"]].append(b)
        last = max(by_gen)
        given = {b["body"]: b["operators"][len("given "):] for b in by_gen[0] if b["operators"].startswith("given ")}
        champ_rows[-1]["champion_is"] = f"hand-drawn {given[champion]}" if champion in given else "evolved"
        row = {"task": task, "replicate": rep, "search": name, "champion": champion, "last_generation": last}
        for trait in TRAITS:
            row[f"{trait}_g0"] = statistics.fmean(b[trait] for b in by_gen[0])
            row[f"{trait}_last"] = statistics.fmean(b[trait] for b in by_gen[last])
            row[f"champion_{trait}"] = next(b[trait] for b in by_gen[last] if b["body"] == champion)
        trait_rows.append(row)
        # raw scores per outer generation: the generation sweep's best per body
        for g in sorted(by_gen):
            raw_path = os.path.join(out, "raw", f"{name}.g{g}.json")
            if not os.path.exists(raw_path):
                continue
            vals = [r["fitness"] for r in json.load(open(raw_path)) if r["valid"]]
            if vals:
                gen_rows.append({"task": task, "replicate": rep, "search": name, "generation": g,
                                 "best": max(vals), "mean": statistics.fmean(vals), "bodies": len(vals)})

    def write(fname, rows):
        if not rows:
            return
        with open(os.path.join(out, fname), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            for r in rows:
                w.writerow({k: (fmt(v, 6) if isinstance(v, float) else v) for k, v in r.items()})

    write("champions.csv", champ_rows)
    write("traits.csv", trait_rows)
    write("generations.csv", gen_rows)

    lines = ["# Evolved bodies against the hand-drawn ones", "",
             "Protocol: docs/study.md, \"Evolved bodies (pre-registered)\". Intervals are 95% t intervals.", ""]
    groups = [(t, [r for r in champ_rows if r["task"] == t]) for t in fresh] + [("all", champ_rows)]
    lines += ["## Champions against the best hand-drawn body (fresh replicates)", "",
              "| task | best hand-drawn (mean) | champion | champion is | champion mean | difference [95% Welch] |",
              "|---|---|---|---|---|---|"]
    for r in champ_rows:
        lines.append(f"| {r['task']} | {r['best_hand_drawn']} ({r['hand_drawn_mean']:.3g}) | {r['champion']} | {r['champion_is']} | "
                     f"{r['champion_mean']:.3g} | {r['difference']:.3g} [{r['ci95_low']:.3g}, {r['ci95_high']:.3g}] |")
    lines += ["", "| task | searches | mean difference over the searches [95% t] | champions above, CI clear of 0 |",
              "|---|---|---|---|"]
    for t, rows in groups:
        m, h = mean_ci([r["difference"] for r in rows])
        above = sum(1 for r in rows if r["ci95_low"] > 0)
        below = sum(1 for r in rows if r["ci95_high"] < 0)
        lines.append(f"| {t} | {len(rows)} | {interval(m, h)} | {above} above, {below} below, "
                     f"{len(rows) - above - below} overlapping |")
    lines += ["", "## Traits: the last outer generation's population minus generation 0's (per search)", "",
              "| task | searches | parts | spines | mirror symmetry |", "|---|---|---|---|---|"]
    for t in list(fresh) + ["all"]:
        rows = [r for r in trait_rows if t == "all" or r["task"] == t]
        cells = [interval(*mean_ci([r[f"{k}_last"] - r[f"{k}_g0"] for r in rows])) for k in TRAITS]
        lines.append(f"| {t} | {len(rows)} | " + " | ".join(cells) + " |")
    g0 = trait_rows[0]
    lines += ["", f"Generation 0 (of the first search): parts {g0['parts_g0']:.3g}, spines "
              f"{g0['spines_g0']:.3g}, mirror symmetry {g0['symmetry_g0']:.3g}.", "",
              "Champions: " + "; ".join(f"{r['search']} {r['champion']} (parts {r['champion_parts']}, spines "
                                         f"{r['champion_spines']}, symmetry {r['champion_symmetry']:.3g})"
                                         for r in trait_rows)]
    if gen_rows:
        lines += ["", "## Raw best and mean inner-search score per outer generation (mean over searches)", "",
                  "| task | generation | best [95% t] | mean [95% t] |", "|---|---|---|---|"]
        for t in fresh:
            for g in sorted({r["generation"] for r in gen_rows if r["task"] == t}):
                rows = [r for r in gen_rows if r["task"] == t and r["generation"] == g]
                lines.append(f"| {t} | {g} | {interval(*mean_ci([r['best'] for r in rows]))} | "
                             f"{interval(*mean_ci([r['mean'] for r in rows]))} |")
    open(os.path.join(out, "summary.md"), "w").write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
