#!/usr/bin/env python3
"""Are two study runs the same results? Per policy and heap size, over the trials both runs
hold (same heap size, heap index and policy): success rate and mean actions over successes,
each with its standard error, and the difference in units of the before run's SE and of the
SE of the difference. Also trials that are identical action for action (timings aside).

    tools/study/equivalence.py BEFORE_DIR AFTER_DIR [--json OUT]

Used for docs/throughput.md: a speed-up must leave every figure within two standard errors.
"""
import argparse
import json
import math
import os
import sys

from trial_lines import trial_lines


def load(folder):
    trials = {}
    for _, _, t in trial_lines(folder):
        trials[(t["num_objects"], t["heap_index"], t["policy"])] = t
    return trials


def outcome(t):
    """the trial without its timings"""
    t = dict(t)
    for k in ("wall_s", "heap_s"):
        t.pop(k, None)
    t["actions"] = [
        {k: v for k, v in a.items() if not k.endswith("_ms")} for a in t["actions"]
    ]
    return t


def stats(trials):
    n = len(trials)
    wins = [t["num_actions"] for t in trials if t["success"]]
    p = len(wins) / n
    mean = sum(wins) / len(wins) if wins else float("nan")
    var = sum((x - mean) ** 2 for x in wins) / (len(wins) - 1) if len(wins) > 1 else float("nan")
    return {
        "trials": n,
        "success": p,
        "se": math.sqrt(p * (1 - p) / n),
        "mean_actions": mean,
        "se_actions": math.sqrt(var / len(wins)) if wins else float("nan"),
    }


def ratio(diff, se):
    return diff / se if se > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--json", help="write the figures to this file")
    args = ap.parse_args()
    a, b = load(args.before), load(args.after)
    common = sorted(set(a) & set(b))
    if not common:
        sys.exit(f"{args.before} and {args.after} share no trial (heap size, heap, policy)")
    same = sum(outcome(a[k]) == outcome(b[k]) for k in common)
    print(f"{len(common)} trials in both runs; {same} identical action for action")
    rows = []
    groups = sorted({(k[0], k[2]) for k in common})
    print("| N | policy | success before | success after | diff / SE before | diff / SE of diff "
          "| mean actions before | mean actions after | diff / SE before | diff / SE of diff |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for n, policy in groups:
        keys = [k for k in common if k[0] == n and k[2] == policy]
        x, y = stats([a[k] for k in keys]), stats([b[k] for k in keys])
        ds, da = y["success"] - x["success"], y["mean_actions"] - x["mean_actions"]
        row = {
            "num_objects": n,
            "policy": policy,
            "before": x,
            "after": y,
            "success_diff_se_before": ratio(ds, x["se"]),
            "success_diff_se_diff": ratio(ds, math.hypot(x["se"], y["se"])),
            "actions_diff_se_before": ratio(da, x["se_actions"]),
            "actions_diff_se_diff": ratio(da, math.hypot(x["se_actions"], y["se_actions"])),
        }
        rows.append(row)
        print(f"| {n} | {policy} | {100 * x['success']:.1f}% +- {100 * x['se']:.1f} "
              f"| {100 * y['success']:.1f}% +- {100 * y['se']:.1f} "
              f"| {row['success_diff_se_before']:+.2f} | {row['success_diff_se_diff']:+.2f} "
              f"| {x['mean_actions']:.2f} +- {x['se_actions']:.2f} "
              f"| {y['mean_actions']:.2f} +- {y['se_actions']:.2f} "
              f"| {row['actions_diff_se_before']:+.2f} | {row['actions_diff_se_diff']:+.2f} |")
    worst = max(max(abs(r["success_diff_se_before"]), abs(r["actions_diff_se_before"])) for r in rows)
    print(f"largest difference: {worst:.2f} SE of the before run")
    if args.json:
        out = {"before": args.before, "after": args.after, "trials": len(common),
               "identical": same, "rows": rows}
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
