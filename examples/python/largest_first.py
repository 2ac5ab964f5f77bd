"""Largest-First (the seed's policy V-3) written in Python over the C++ planners.

The target first when it is visible, then the other objects by visible area, largest first
(ties to the lower label); on each, the better of the suction and jaw plans, executed if its
quality is above the object's threshold. On the same heaps it gives the same trials as the
C++ policy (tests/python checks it):

    PYTHONPATH=build/python python3 examples/python/largest_first.py --heaps 3
"""

import argparse

import numpy as np

import mechsearch


def largest_first_priority(obs):
    """The visible labels, target first, then by area (largest first, ties to the lower)."""
    area = np.bincount(obs["labels"].ravel())
    labels = [int(l) for l in np.argsort(-area[1:], kind="stable") + 1 if area[l]]
    target = int(obs["target_label"])
    if target in labels:
        labels.remove(target)
        labels.insert(0, target)
    return labels


def seed_rule(env, obs, priority):
    """The first grasp above its object's threshold (Largest-First does not push)."""
    threshold = env.thresholds()["t_thresh"]
    for label in priority:
        best = None
        for primitive in ("suction", "jaw"):
            a = env.plan(primitive, label)
            if a["valid"] and (best is None or a["quality"] > best["quality"]):
                best = a  # ties go to suction, as in C++
        if best is not None and best["quality"] > threshold:
            return best
    return {"primitive": "stop", "reason": "no grasp above its threshold"}


def run_episode(env, heap_index, policy_name="largest-first"):
    """One trial on heap `heap_index`; the trial's record (a line of trials.jsonl)."""
    obs, info = env.reset(options={"heap_index": heap_index, "policy": policy_name})
    while obs is not None:
        obs, reward, terminated, truncated, info = env.step(
            seed_rule(env, obs, largest_first_priority(obs)))
        if terminated or truncated:
            break
    return info["trial"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--heaps", type=int, default=3)
    parser.add_argument("--objects", default=None, help="object set folder (default: built-in)")
    args = parser.parse_args()
    env = mechsearch.SearchEnv(num_objects=args.num_objects, objects=args.objects, rgb=False)
    for i in range(args.heaps):
        t = run_episode(env, i)
        print(f"heap {i}: {t['end']} after {t['num_actions']} actions")


if __name__ == "__main__":
    main()
