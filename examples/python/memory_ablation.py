"""The ablation of Largest-First + Memory (issue 16), as Python policies run by mechsearch.bench.

Each variant switches one idea of the C++ policy (policies/search/largest_first_memory_search.cc)
off; the C++ policies themselves give "everything on" and "memory off" (Largest-First):

  memory-target-first   the target keeps first place after its own grasp failed
  memory-never-cleared  failures count for the whole trial, not only since the scene changed

    PYTHONPATH=build/python python3 examples/python/memory_ablation.py --out out/ablation \\
        --num-objects 15 --heaps 200 --jobs 2

then `mechsearch study report out/ablation --out out/ablation/report`.
"""

import argparse
import json

import mechsearch
from largest_first import largest_first_priority

def label_at(obs, world):
    """The label at the pixel a world point projects to (0: none), as the C++ policy finds it."""
    return mechsearch.label_at(obs["labels"], obs["intrinsics"], obs["camera_pose"], world)

def recent_failures(obs, cleared_on_change=True):
    """Failed grasps by the label their grasp point falls on now, since the scene last changed
    (a grasp that got its object out, or an executed push); with cleared_on_change=False,
    over the whole trial."""
    failures = {}
    for a in obs["history"]:
        if a["success"]:
            if cleared_on_change:
                failures.clear()
            continue
        if a["primitive"] == "push":
            continue
        label = label_at(obs, a["position"])
        if label > 0:
            failures[label] = failures.get(label, 0) + 1
    return failures

def memory_policy(name, target_waits=True, cleared_on_change=True, pushes=False):
    """Largest-First + Memory with the given ideas on or off."""

    def prioritize(obs):
        labels = largest_first_priority(obs)
        failures = recent_failures(obs, cleared_on_change)
        if not target_waits:
            failures.pop(int(obs["target_label"]), None)
        return sorted(labels, key=lambda l: failures.get(l, 0))  # stable: ties keep the order

    prioritize.policy_name = name
    prioritize.pushes = pushes
    return prioritize

def run_ablation(description, policies, default_simulator="physical"):
    """Parses the ablation scripts' options and runs `policies` on the same heaps by bench."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--out", required=True)
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--heaps", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--simulator", default=default_simulator, choices=["physical", "seed"])
    parser.add_argument("--config", default=None, help="a configuration file (JSON) to start from")
    parser.add_argument("--objects", default=None, help="object set folder (default: built-in)")
    parser.add_argument("--resume", action="store_true")
    args = parser.parse_args()
    config = {}
    if args.config:
        with open(args.config) as f:
            config = json.load(f)
    config.setdefault("trial", {})["simulator"] = args.simulator
    r = mechsearch.bench(policies, args.out, num_objects=args.num_objects, heaps=args.heaps,
                         jobs=args.jobs, objects=args.objects, resume=args.resume, config=config)
    print(f"{r['trials_run']} trials run ({r['trials_skipped']} already there) in "
          f"{r['wall_s']:.0f} s -> {args.out}")


def main():
    run_ablation(__doc__.splitlines()[0], [
        "largest-first", "largest-first-memory",
        memory_policy("memory-target-first", target_waits=False),
        memory_policy("memory-never-cleared", cleared_on_change=False),
    ])


if __name__ == "__main__":
    main()
