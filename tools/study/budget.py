#!/usr/bin/env python3
"""Where a study's worker time goes, and what a wall-time target leaves for each part.

Per heap size and for the whole run: the worker seconds of a trial, split into its heap's generation (shared by the
trials of that heap), executing actions, rendering, planning and the rest of the trial (its
bookkeeping, the policy itself), each as seconds per trial and as a share; then the trials/s
those figures allow on W workers, and the seconds per trial a target of T minutes for M trials
allows.

    tools/study/budget.py RUN_DIR [--workers 2] [--target-minutes 30 --target-trials 15000]
                                 [--json OUT]

Used for docs/throughput.md: the budget of issue 14's targets against the measured split.
"""
import argparse
import json
import os
import sys
from collections import defaultdict

from trial_lines import trial_lines

PARTS = ("heap", "execute", "render", "plan", "other")


def load(folder):
    trials = []
    for path, number, t in trial_lines(folder):
        for key in ("num_objects", "heap_index", "wall_s", "heap_s", "actions"):
            if key not in t:
                sys.exit(f"{path}:{number}: a trial without {key}")
        trials.append(t)
    if not trials:
        sys.exit(f"{os.path.join(folder, 'trials.jsonl')}: no trials")
    return trials


def budget(trials, workers, target_s_per_trial):
    # the trials of one heap share its generation
    per_heap = defaultdict(int)
    for t in trials:
        per_heap[(t["num_objects"], t["heap_index"])] += 1
    sums = defaultdict(lambda: defaultdict(float))
    counts = defaultdict(int)
    for t in trials:
        n = t["num_objects"]
        acts = t["actions"]
        execute = sum(a.get("execute_ms", 0.0) for a in acts) / 1e3
        render = sum(a.get("render_ms", 0.0) for a in acts) / 1e3
        plan = sum(a.get("plan_ms", 0.0) for a in acts) / 1e3
        heap = t["heap_s"] / per_heap[(n, t["heap_index"])]
        parts = {"heap": heap, "execute": execute, "render": render, "plan": plan,
                 "other": max(0.0, t["wall_s"] - execute - render - plan)}
        for k, v in parts.items():
            sums[n][k] += v
        sums[n]["actions"] += len(acts)
        counts[n] += 1
    # the whole study: every trial of every size
    for n in list(sums):
        for k, v in sums[n].items():
            sums["all"][k] += v
        counts["all"] += counts[n]
    rows = []
    for n in sorted(k for k in sums if k != "all") + ["all"]:
        c = counts[n]
        mean = {k: sums[n][k] / c for k in PARTS}
        total = sum(mean.values())
        row = {"num_objects": n, "trials": c, "actions_per_trial": sums[n]["actions"] / c,
               "worker_s_per_trial": total,
               "trials_per_s_on_workers": workers / total if total > 0 else None}
        for k in PARTS:
            row[k + "_s"] = mean[k]
            row[k + "_share"] = mean[k] / total if total > 0 else None
        if target_s_per_trial is not None:
            row["target_worker_s_per_trial"] = target_s_per_trial
            row["over_target"] = total / target_s_per_trial
            # what the execution may cost if nothing else changed
            row["execute_s_allowed"] = target_s_per_trial - (total - mean["execute"])
        rows.append(row)
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run", help="a study run folder (its trials.jsonl)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--target-minutes", type=float, default=None)
    p.add_argument("--target-trials", type=int, default=15000)
    p.add_argument("--json", help="write the figures here")
    a = p.parse_args()
    if a.workers < 1:
        sys.exit("--workers: at least 1")
    if a.target_minutes is not None and (a.target_minutes <= 0 or a.target_trials <= 0):
        sys.exit("--target-minutes and --target-trials: positive")
    target = (a.workers * 60.0 * a.target_minutes / a.target_trials
              if a.target_minutes is not None else None)
    rows = budget(load(a.run), a.workers, target)
    print(f"{a.run}: worker seconds per trial (share), {a.workers} workers")
    head = f"{'N':>3} {'trials':>6} {'acts':>5} " + " ".join(f"{k:>14}" for k in PARTS)
    head += f" {'total':>7} {'trials/s':>8}"
    if target is not None:
        head += f" {'target':>7} {'over':>5} {'exec allowed':>12}"
    print(head)
    for r in rows:
        line = f"{r['num_objects']:>3} {r['trials']:>6} {r['actions_per_trial']:>5.1f} "
        line += " ".join(f"{r[k + '_s']:>7.3f} ({100 * r[k + '_share']:>3.0f}%)" for k in PARTS)
        line += f" {r['worker_s_per_trial']:>7.3f} {r['trials_per_s_on_workers']:>8.2f}"
        if target is not None:
            line += (f" {r['target_worker_s_per_trial']:>7.3f} {r['over_target']:>4.1f}x"
                     f" {r['execute_s_allowed']:>12.3f}")
        print(line)
    if a.json:
        tmp = a.json + ".partial"
        with open(tmp, "w") as f:
            json.dump({"run": a.run, "workers": a.workers, "target_minutes": a.target_minutes,
                       "target_trials": a.target_trials, "rows": rows}, f, indent=1)
            f.write("\n")
        os.replace(tmp, a.json)


if __name__ == "__main__":
    main()
