#!/usr/bin/env python3
"""What robust training buys: two sweeps' champions on the same held-out panel.

  tests/bench/robust_gain.py NOMINAL.json ROBUST.json [--markdown] [--csv FILE]

NOMINAL.json and ROBUST.json are `ercs-query --db DB --json robustness` of a
nominally trained sweep and of the same sweep trained on scenarios
([robustness] scenarios = K), each scored by `ercs-master panel` with the
same seed, scenario count, tasks and perturbation ranges (checked: otherwise
the champions did not meet the same draws and the comparison is refused).

Champions are paired by (morphology, trained task, scored task, replicate
order). Per pair, robust minus nominal of: the champion's nominal score (what
robust training costs unperturbed), its held-out mean and its CVaR10 (mean of
the worst tenth of the held-out scenarios). An instance's difference is the
mean over its replicates; per (task, type) and per task the mean over
instances with a 95% percentile-bootstrap interval over the instances
(10,000 resamples, fixed seed; none with fewer than 3 instances), and the
count of instances where robust training did better with a two-sided exact
sign test (ties dropped). Only each champion's own task is compared (the
task it was trained on); transfer rows are left to the report.
"""
import csv
import json
import math
import random
import sys

TASKS = ["level", "rotation", "slippery", "weighted", "unlevel", "rough"]
TYPES = ["snake", "starfish", "insect"]
METRICS = [("nominal", "nominal"), ("mean", "held-out mean"), ("cvar10", "CVaR10")]
RESAMPLES = 10000


def task_word(label):
    """ercs-query prints task labels ('level locomotion', ...); the first word names it."""
    word = label.split()[0].lower()
    return word if word in TASKS else label


def load(path):
    with open(path) as f:
        d = json.load(f)
    for key in ("rows", "seed", "scenarios", "tasks", "perturbation", "finished"):
        if key not in d:
            sys.exit(f"{path}: not the output of `ercs-query --json robustness` (no '{key}')")
    return d


def own_rows(d):
    """{(morphology, task): [row, ...] in experiment order} for each champion's own task."""
    out = {}
    for r in sorted(d["rows"], key=lambda r: r["experiment"]):
        if r["trained_task"] != r["task"]:
            continue
        if r["nominal"] is None:
            continue
        out.setdefault((r["morphology"], task_word(r["task"])), []).append(r)
    return out


def bootstrap_ci(values, seed):
    if len(values) < 3:
        return (math.nan, math.nan)
    rng = random.Random(seed)
    n = len(values)
    means = sorted(sum(rng.choice(values) for _ in range(n)) / n for _ in range(RESAMPLES))
    return (means[int(0.025 * RESAMPLES)], means[int(0.975 * RESAMPLES) - 1])


def sign_test(diffs):
    """(wins, losses, two-sided exact p) of the signs, ties dropped."""
    wins = sum(1 for x in diffs if x > 0)
    losses = sum(1 for x in diffs if x < 0)
    n = wins + losses
    if n == 0:
        return wins, losses, math.nan
    k = min(wins, losses)
    p = 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n
    return wins, losses, min(1.0, p)


def median(xs):
    xs = sorted(xs)
    if not xs:
        return math.nan
    mid = len(xs) // 2
    return xs[mid] if len(xs) % 2 else (xs[mid - 1] + xs[mid]) / 2


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    return f"{x:.{digits}g}" if abs(x) < 1e-3 and x != 0 else f"{x:.{digits}f}"


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    markdown = "--markdown" in argv
    csv_path = None
    if "--csv" in argv:
        i = argv.index("--csv")
        if i + 1 >= len(argv):
            sys.exit("--csv needs a file name")
        csv_path = argv[i + 1]
        args = [a for a in args if a != csv_path]
    if len(args) != 2:
        sys.exit(__doc__)
    nominal, robust = load(args[0]), load(args[1])
    for key in ("seed", "scenarios", "tasks", "perturbation"):
        if nominal[key] != robust[key]:
            sys.exit(f"the two panels differ in '{key}' ({nominal[key]!r} against {robust[key]!r}): "
                     "their champions did not meet the same scenarios; score both with the same "
                     "ercs-master panel --seed, --scenarios, --tasks and --perturbation")
    for name, d in (("nominal", nominal), ("robust", robust)):
        if not d["finished"]:
            print(f"warning: the {name} sweep's panel is unfinished", file=sys.stderr)
    n_rows, r_rows = own_rows(nominal), own_rows(robust)
    if set(n_rows) != set(r_rows):
        only = sorted(set(n_rows) ^ set(r_rows))
        sys.exit(f"the sweeps have different (morphology, task) pairs, e.g. {only[:3]}")

    pairs = []  # per champion pair
    for (morph, task), nr in sorted(n_rows.items()):
        rr = r_rows[(morph, task)]
        if len(nr) != len(rr):
            sys.exit(f"{morph} at {task}: {len(nr)} nominal champions against {len(rr)} robust ones")
        for rep, (a, b) in enumerate(zip(nr, rr)):
            pairs.append({"morphology": morph, "type": morph.split("-")[0], "task": task, "replicate": rep,
                          "nominal_experiment": a["experiment"], "robust_experiment": b["experiment"],
                          **{f"{m}_nominal_trained": a[m] for m, _ in METRICS},
                          **{f"{m}_robust_trained": b[m] for m, _ in METRICS},
                          **{f"{m}_gain": b[m] - a[m] for m, _ in METRICS}})
    # instance means over replicates
    inst = {}
    for p in pairs:
        inst.setdefault((p["task"], p["type"], p["morphology"]), []).append(p)
    inst_gain = {k: {m: sum(p[f"{m}_gain"] for p in v) / len(v) for m, _ in METRICS} for k, v in inst.items()}
    inst_base = {k: {m: sum(p[f"{m}_nominal_trained"] for p in v) / len(v) for m, _ in METRICS}
                 for k, v in inst.items()}

    def summary(keys, seed):
        out = {"instances": len(keys)}
        for m, _ in METRICS:
            g = [inst_gain[k][m] for k in keys]
            base = [inst_base[k][m] for k in keys]
            out[f"{m}_base"] = sum(base) / len(base)
            out[f"{m}_gain"] = sum(g) / len(g)
            out[f"{m}_ci"] = bootstrap_ci(g, seed)
            out[f"{m}_signs"] = sign_test(g)
        return out

    tasks = [t for t in TASKS if any(k[0] == t for k in inst)]
    rows = []
    for ti, task in enumerate(tasks):
        for yi, typ in enumerate(TYPES):
            keys = sorted(k for k in inst if k[0] == task and k[1] == typ)
            if keys:
                rows.append((task, typ, summary(keys, 1000 * ti + yi)))
        rows.append((task, "all", summary(sorted(k for k in inst if k[0] == task), 1000 * ti + 99)))
    rows.append(("all", "all", summary(sorted(inst), 999999)))

    if csv_path:
        with open(csv_path, "w", newline="") as f:
            w = csv.writer(f)
            head = ["task", "type", "instances"]
            for m, _ in METRICS:
                head += [f"{m}_nominal_trained", f"{m}_gain", f"{m}_gain_ci_low", f"{m}_gain_ci_high",
                         f"{m}_robust_better", f"{m}_robust_worse", f"{m}_sign_p"]
            w.writerow(head)
            for task, typ, s in rows:
                line = [task, typ, s["instances"]]
                for m, _ in METRICS:
                    wins, losses, p = s[f"{m}_signs"]
                    line += [repr(s[f"{m}_base"]), repr(s[f"{m}_gain"]), repr(s[f"{m}_ci"][0]),
                             repr(s[f"{m}_ci"][1]), wins, losses, repr(p)]
                w.writerow(line)
        with open(csv_path.replace(".csv", "") + "_pairs.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(pairs[0].keys()))
            w.writeheader()
            for p in pairs:
                w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in p.items()})

    print(f"{len(pairs)} champion pairs, {len(inst)} instances; panel seed {nominal['seed']}, "
          f"{nominal['scenarios']} held-out scenarios, tasks {nominal['tasks']}")
    if markdown:
        print()
        print("| task | type | n | nominal (nominal-trained) | nominal: robust - nominal [95% CI] | "
              "held-out mean (nominal-trained) | held-out mean: gain [95% CI] | CVaR10 (nominal-trained) | "
              "CVaR10: gain [95% CI] | mean better / worse (sign p) | CVaR10 better / worse (sign p) |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
    for task, typ, s in rows:
        cells = [task, typ, str(s["instances"])]
        for m, _ in METRICS:
            lo, hi = s[f"{m}_ci"]
            ci = f" [{fmt(lo)}, {fmt(hi)}]" if not math.isnan(lo) else ""
            cells += [fmt(s[f"{m}_base"]), f"{fmt(s[f'{m}_gain'])}{ci}"]
        for m in ("mean", "cvar10"):
            wins, losses, p = s[f"{m}_signs"]
            cells.append(f"{wins} / {losses} (p {fmt(p, 2)})")
        print("| " + " | ".join(cells) + " |" if markdown else "  ".join(cells))
    # scale-free: the raw "all" rows are dominated by the tasks with large scores
    rel = {m: median([p[f"{m}_gain"] / abs(p[f"{m}_nominal_trained"]) for p in pairs
                      if p[f"{m}_nominal_trained"] != 0]) for m, _ in METRICS}
    keep = {w: median([p[f"mean_{w}_trained"] / p[f"nominal_{w}_trained"] for p in pairs
                       if p[f"nominal_{w}_trained"] > 0]) for w in ("nominal", "robust")}
    print()
    print(f"relative to the nominal-trained champion (median over the {len(pairs)} pairs): nominal score "
          f"{100 * rel['nominal']:+.1f}%, held-out mean {100 * rel['mean']:+.1f}%, CVaR10 {100 * rel['cvar10']:+.1f}%; "
          f"held-out mean / nominal score: nominal-trained {keep['nominal']:.2f}, robust-trained {keep['robust']:.2f}")


if __name__ == "__main__":
    main(sys.argv)
