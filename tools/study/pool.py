#!/usr/bin/env python3
"""Pools before/after comparisons of disjoint heap sets into one. Each input is the JSON of
`equivalence.py --json` (or a list of its rows); per policy (and heap size where given), the
trials, successes and actions over successes are added up exactly from each set's figures
(success rate, mean actions and its standard error with n - 1), and the pooled success rate
and mean actions are printed with their standard errors and the difference in units of the
SE of the difference.

    tools/study/pool.py SET.json [SET.json ...] [--json OUT]

Used for docs/throughput.md section 3: the executor's shortcuts over several sets of heaps.
"""
import argparse
import json
import math
import os
import sys


def rows_of(path):
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"{path}: {e}")
    rows = data["rows"] if isinstance(data, dict) else data
    for r in rows:
        for side in ("before", "after"):
            if not all(k in r.get(side, {}) for k in ("trials", "success", "mean_actions",
                                                       "se_actions")):
                sys.exit(f"{path}: a row without {side} trials, success or actions")
    return rows


def sums(figures):
    """trials, successes, sum and sum of squares of the actions over successes"""
    n = figures["trials"]
    k = round(figures["success"] * n)
    mean, se = figures["mean_actions"], figures["se_actions"]
    var = se * se * k if k > 1 else 0.0  # the sample variance, n - 1
    return n, k, mean * k, (k - 1) * var + k * mean * mean


def pooled(parts):
    n = sum(p[0] for p in parts)
    k = sum(p[1] for p in parts)
    s = sum(p[2] for p in parts)
    ss = sum(p[3] for p in parts)
    p = k / n
    mean = s / k if k else float("nan")
    var = (ss - k * mean * mean) / (k - 1) if k > 1 else float("nan")
    return {"trials": n, "success": p, "se": math.sqrt(p * (1 - p) / n), "mean_actions": mean,
            "se_actions": math.sqrt(var / k) if k > 1 else float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sets", nargs="+", help="equivalence.py JSON files of disjoint heap sets")
    ap.add_argument("--json", help="write the pooled figures here")
    args = ap.parse_args()
    sets = [rows_of(path) for path in args.sets]
    # older files name no heap size: then the sets must be of one size, pooled by policy
    by_size = all("num_objects" in r for rows in sets for r in rows)
    sizes = {r["num_objects"] for rows in sets for r in rows if "num_objects" in r}
    if not by_size and len(sizes) > 1:
        sys.exit(f"a set names no heap size and the others name several: {sorted(sizes)}")
    groups = {}
    for rows in sets:
        for r in rows:
            key = (r.get("num_objects") if by_size else next(iter(sizes), None), r["policy"])
            g = groups.setdefault(key, {"before": [], "after": [], "sets": 0})
            g["before"].append(sums(r["before"]))
            g["after"].append(sums(r["after"]))
            g["sets"] += 1
    out = []
    print("| policy | trials | success before | success after | diff / SE of diff "
          "| mean actions before | mean actions after | diff / SE of diff |")
    print("|---|---|---|---|---|---|---|---|")
    for (n, policy), g in sorted(groups.items(), key=lambda kv: (kv[0][0] or 0, kv[0][1])):
        if g["sets"] != len(args.sets):
            sys.exit(f"{policy}: in {g['sets']} of the {len(args.sets)} sets")
        x, y = pooled(g["before"]), pooled(g["after"])
        ds = (y["success"] - x["success"]) / math.hypot(x["se"], y["se"])
        da = (y["mean_actions"] - x["mean_actions"]) / math.hypot(x["se_actions"],
                                                                  y["se_actions"])
        row = {"policy": policy, "trials": x["trials"], "before": x, "after": y,
               "success_diff_se_diff": ds, "actions_diff_se_diff": da}
        if n is not None:
            row["num_objects"] = n
        out.append(row)
        print(f"| {policy} | {x['trials']} | {100 * x['success']:.1f}% +- {100 * x['se']:.1f} "
              f"| {100 * y['success']:.1f}% +- {100 * y['se']:.1f} | {ds:+.2f} "
              f"| {x['mean_actions']:.2f} +- {x['se_actions']:.2f} "
              f"| {y['mean_actions']:.2f} +- {y['se_actions']:.2f} | {da:+.2f} |")
    if args.json:
        tmp = args.json + ".partial"
        with open(tmp, "w") as f:
            json.dump({"sets": args.sets, "rows": out}, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
