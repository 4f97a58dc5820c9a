#!/usr/bin/env python3
"""Two body_finding.sh variants side by side, paired by seed (docs/study.md,
"Evolved bodies (pre-registered)": inherited genes against none).

  tests/bench/body_finding_compare.py PLAIN_OUT OTHER_OUT [--task level]

Per seed (replicate r of the task): the other variant's champion minus the
plain one's over their fresh replicates (Welch 95% interval), and the last
outer generation's raw best (other minus plain); then the mean of each over
the seeds with a 95% t interval. Standard library only.
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from body_finding import mean_ci, welch  # noqa: E402


def load(out, task):
    searches = {}
    with open(os.path.join(out, "searches.txt")) as f:
        for line in f:
            if line.strip():
                t, rep, name, champion = line.split()
                if t == task:
                    searches[int(rep)] = (name, champion)
    fresh = {}
    for r in json.load(open(os.path.join(out, f"fresh-{task}.json"))):
        body = os.path.basename(r["morphology"])
        fresh.setdefault(body[:-5] if body.endswith(".ercs") else body, []).append(r["fitness"])
    last = {}
    for rep, (name, _) in searches.items():
        gens = sorted(int(f[len(name) + 2:-5]) for f in os.listdir(os.path.join(out, "raw"))
                      if f.startswith(name + ".g") and f.endswith(".json"))
        rows = json.load(open(os.path.join(out, "raw", f"{name}.g{gens[-1]}.json")))
        last[rep] = max(r["fitness"] for r in rows if r["valid"])
    return searches, fresh, last


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("plain")
    ap.add_argument("other")
    ap.add_argument("--task", default="level")
    a = ap.parse_args()
    ps, pf, pl = load(a.plain, a.task)
    os_, of, ol = load(a.other, a.task)
    seeds = sorted(set(ps) & set(os_))
    if not seeds:
        sys.exit(f"body_finding_compare.py: no seed of {a.task} in both folders")
    lines = [f"# {a.other} against {a.plain}"
             f" at {a.task}, paired by seed", "",
             "| seed | plain champion (fresh mean) | other champion (fresh mean) | other - plain [95% Welch] | "
             "last generation's raw best: plain, other |", "|---|---|---|---|---|"]
    diffs, best_diffs = [], []
    for r in seeds:
        pc, oc = ps[r][1], os_[r][1]
        d, h = welch(of[oc], pf[pc])
        diffs.append(d)
        best_diffs.append(ol[r] - pl[r])
        lines.append(f"| {r} | {pc} ({statistics.fmean(pf[pc]):.3g}) | {oc} ({statistics.fmean(of[oc]):.3g}) | "
                     f"{d:.3g} [{d - h:.3g}, {d + h:.3g}] | {pl[r]:.4g}, {ol[r]:.4g} |")
    m, h = mean_ci(diffs)
    mb, hb = mean_ci(best_diffs)
    verdict = "undecided" if h is None or (m - h <= 0 <= m + h) else ("helps" if m - h > 0 else "hurts")
    lines += ["", f"Mean over {len(seeds)} seeds of the champions' difference: {m:.3g}"
              + ("" if h is None else f" [{m - h:.3g}, {m + h:.3g}]") + f": **{verdict}**.",
              f"Mean over the seeds of the last generation's raw best difference: {mb:.3g}"
              + ("" if hb is None else f" [{mb - hb:.3g}, {mb + hb:.3g}]") + "."]
    print("\n".join(lines))


if __name__ == "__main__":
    main()
