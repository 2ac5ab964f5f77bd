#!/usr/bin/env python3
"""Policies against a baseline on the same heaps. Reads the trials of one or more study runs
of the same heaps (e.g. the seed's five in one folder, a new policy in another) and prints,
per heap size and policy: success rate and mean actions over successes (each +- its standard
error), the shares of trials solved within 5 and within 10 actions, and, on the heaps that
both the policy and the baseline solve, both means and their ratio.

    tools/study/paired.py RUN [RUN ...] [--baseline largest-first] [--json OUT]

A trial (heap size, heap index, policy) held by two runs is an error, and so is a heap made
from another seed in another run: they would not be the same heaps.
"""
import argparse
import json
import math
import os
import sys

from trial_lines import trial_lines


def load(folders):
    """(N, heap, policy) -> trial, over every folder; exits naming a clash"""
    trials, seeds = {}, {}
    for folder in folders:
        for path, number, t in trial_lines(folder):
            try:
                key = (t["num_objects"], t["heap_index"], t["policy"])
                heap = key[:2]
                seed = t["heap_seed"]
            except (TypeError, KeyError) as e:
                sys.exit(f"{path}:{number}: not a trial line ({e})")
            if t.get("end") == "heap_failed":
                continue
            if key in trials:
                sys.exit(f"{path}:{number}: {key[2]} on heap {key[1]} at N = {key[0]} "
                         f"is already in {trials[key][1]}")
            if seeds.setdefault(heap, (seed, path))[0] != seed:
                sys.exit(f"{path}:{number}: heap {heap[1]} at N = {heap[0]} was made from "
                         f"another seed than in {seeds[heap][1]}: not the same heaps")
            trials[key] = (t, path)
    return {k: t for k, (t, _) in trials.items()}


def mean_se(values):
    if not values:
        return None, None
    m = sum(values) / len(values)
    if len(values) < 2:
        return m, 0.0
    var = sum((v - m) ** 2 for v in values) / (len(values) - 1)
    return m, math.sqrt(var / len(values))


def summarize(trials, baseline):
    sizes = sorted({k[0] for k in trials})
    policies = []
    for k in trials:
        if k[2] not in policies:
            policies.append(k[2])
    rows = []
    for n in sizes:
        base = {k[1]: t for k, t in trials.items() if k[0] == n and k[2] == baseline}
        for p in policies:
            mine = {k[1]: t for k, t in trials.items() if k[0] == n and k[2] == p}
            if not mine:
                continue
            wins = [t["num_actions"] for t in mine.values() if t["success"]]
            rate = len(wins) / len(mine)
            mean, se = mean_se(wins)
            row = {"num_objects": n, "policy": p, "trials": len(mine), "success_rate": rate,
                   "success_se": math.sqrt(rate * (1 - rate) / len(mine)),
                   "mean_actions": mean, "mean_actions_se": se,
                   "within_5": sum(1 for a in wins if a <= 5) / len(mine),
                   "within_10": sum(1 for a in wins if a <= 10) / len(mine)}
            both = [h for h, t in mine.items() if t["success"] and h in base and
                    base[h]["success"]]
            if both and p != baseline:
                a = sum(mine[h]["num_actions"] for h in both) / len(both)
                b = sum(base[h]["num_actions"] for h in both) / len(both)
                row.update({"both_solve": len(both), "mean_actions_on_both": a,
                            "baseline_mean_actions_on_both": b, "ratio_on_both": a / b})
            if p != baseline and base and mean is not None:
                base_wins = [t["num_actions"] for t in base.values() if t["success"]]
                if base_wins:
                    row["ratio_of_means"] = mean / (sum(base_wins) / len(base_wins))
            rows.append(row)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="study run folders of the same heaps")
    parser.add_argument("--baseline", default="largest-first")
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()
    rows = summarize(load(args.runs), args.baseline)
    print(f"{'N':>3} {'policy':<28} {'trials':>6} {'success':>14} {'mean actions':>14} "
          f"{'<=5':>6} {'<=10':>6}   on heaps both solve: {'policy':>6} {args.baseline:>14} "
          f"{'ratio':>6}")
    for r in rows:
        mean = (f"{r['mean_actions']:.2f} +- {r['mean_actions_se']:.2f}"
                if r["mean_actions"] is not None else "-")
        both = (f"{r['both_solve']:>5} heaps: {r['mean_actions_on_both']:6.2f} "
                f"{r['baseline_mean_actions_on_both']:14.2f} {r['ratio_on_both']:6.3f}"
                if "both_solve" in r else "")
        print(f"{r['num_objects']:>3} {r['policy']:<28} {r['trials']:>6} "
              f"{100 * r['success_rate']:6.1f}% +- {100 * r['success_se']:3.1f} {mean:>14} "
              f"{100 * r['within_5']:5.1f}% {100 * r['within_10']:5.1f}%   {both}")
    if args.json:
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump({"runs": args.runs, "baseline": args.baseline, "rows": rows}, f, indent=1)
            f.write("\n")
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
