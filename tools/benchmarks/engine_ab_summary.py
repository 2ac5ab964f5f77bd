#!/usr/bin/env python3
"""The medians of tools/benchmarks/engine_ab.sh's runs, build A against build B.

Reads OUT/{a,b}/rK/ (profile_nN.json, budget_MODE.json, the study folders, peer.json), prints
one table and writes OUT/summary.json: per figure, each build's median over the rounds (and
the rounds' values), and B over A.

    tools/benchmarks/engine_ab_summary.py OUT [--label-a TEXT] [--label-b TEXT]
"""
import argparse
import glob
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "study"))
from trial_lines import trial_lines  # noqa: E402


def phase_ms(profile, name, key="median_ms"):
    for p in profile["phases"]:
        if p["phase"] == name:
            return p[key]
    return None


def heap_seconds(folder, n):
    # each heap of size n's generation, once (its trials share it)
    seen = {}
    for _, _, t in trial_lines(folder):
        if t["num_objects"] == n:
            seen[t["heap_index"]] = t["heap_s"]
    return statistics.median(seen.values()) if seen else None


def round_figures(d):
    f = {}
    for n in (10, 15, 20):
        path = os.path.join(d, f"profile_n{n}.json")
        if os.path.exists(path):
            with open(path) as fh:
                p = json.load(fh)
            f[f"heap_ms_per_step_n{n}"] = phase_ms(p, "heap: mj_step (all)")
            f[f"rollout_ms_per_step_n{n}"] = phase_ms(p, "rollout: mj_step (all)")
            # shares of the rollouts' whole step time (totals, not medians of medians)
            f[f"collision_share_n{n}"] = None
            step = phase_ms(p, "rollout: mj_step (all)", "total_ms")
            col = phase_ms(p, "rollout:   collision (broad + narrow)", "total_ms")
            solve = phase_ms(p, "rollout:   constraint solve", "total_ms")
            if step and col is not None and solve is not None:
                f[f"collision_share_n{n}"] = col / step
                f[f"solver_share_n{n}"] = solve / step
    for mode in ("seed", "physical"):
        path = os.path.join(d, f"budget_{mode}.json")
        if os.path.exists(path):
            with open(path) as fh:
                rows = json.load(fh)["rows"]
            row = next(r for r in rows if r["num_objects"] == "all")
            f[f"{mode}_worker_s_per_trial"] = row["worker_s_per_trial"]
            n15 = next((r for r in rows if r["num_objects"] == 15), None)
            if n15:
                f[f"{mode}_heap_s_per_trial_n15"] = n15["heap_s"]
                f[f"{mode}_worker_s_per_trial_n15"] = n15["worker_s_per_trial"]
            f[f"{mode}_execute_s_per_trial"] = row["execute_s"]
            f[f"{mode}_heap_s_per_trial"] = row["heap_s"]
            f[f"{mode}_heap_generation_s_n15"] = heap_seconds(os.path.join(d, mode), 15)
            ok = [t["success"] for _, _, t in trial_lines(os.path.join(d, mode))]
            f[f"{mode}_success"] = sum(ok) / len(ok)
    path = os.path.join(d, "peer.json")
    if os.path.exists(path):
        with open(path) as fh:
            peer = json.load(fh)
        for e in peer["engines"]:
            f[f"peer_{e['engine'].lower()}_heaps_per_s"] = e["heaps_per_s"]
            f[f"peer_{e['engine'].lower()}_median_penetration_mm"] = e["median_max_penetration_mm"]
        f["peer_mujoco_over_bullet"] = peer["mujoco_over_bullet_heaps_per_s"]
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--label-a", default="A")
    ap.add_argument("--label-b", default="B")
    a = ap.parse_args()
    sides = {}
    for side in ("a", "b"):
        rounds = sorted(glob.glob(os.path.join(a.out, side, "r*")))
        if not rounds:
            sys.exit(f"{os.path.join(a.out, side)}: no rounds")
        sides[side] = [round_figures(r) for r in rounds]
    keys = sorted(set().union(*[set(f) for s in sides.values() for f in s]))
    figures = {}
    print(f"A: {a.label_a}\nB: {a.label_b}")
    print(f"{'figure':<40} {'A (median)':>12} {'B (median)':>12} {'B / A':>7}")
    for k in keys:
        vals = {s: [f[k] for f in sides[s] if f.get(k) is not None] for s in sides}
        med = {s: statistics.median(v) if v else None for s, v in vals.items()}
        ratio = med["b"] / med["a"] if med["a"] and med["b"] is not None else None
        figures[k] = {"a": med["a"], "b": med["b"], "b_over_a": ratio,
                      "a_rounds": vals["a"], "b_rounds": vals["b"]}
        show = lambda x: f"{x:12.4f}" if x is not None else f"{'-':>12}"  # noqa: E731
        print(f"{k:<40} {show(med['a'])} {show(med['b'])} "
              f"{(f'{ratio:7.2f}' if ratio is not None else '      -')}")
    tmp = os.path.join(a.out, "summary.json.partial")
    with open(tmp, "w") as fh:
        json.dump({"a": a.label_a, "b": a.label_b, "rounds": len(sides["a"]),
                   "figures": figures}, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, os.path.join(a.out, "summary.json"))


if __name__ == "__main__":
    main()
