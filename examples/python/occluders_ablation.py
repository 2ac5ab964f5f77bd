"""The ablation of Occluders-First (issue 16), as Python policies run by mechsearch.bench.

Each variant switches one idea of the C++ policy (policies/search/occluders_first_search.cc)
off; the C++ policies give the rest on the same heaps:

  largest-first              no idea on (the seed's policy)
  largest-first-memory       the memory rule alone
  occluders-first            everything on
  occluders-no-memory        what covers or touches the target first, no memory
  occluders-no-near          the cover first, then Largest-First (nothing for what only touches)
  occluders-first-push       everything on, pushing when no grasp passes t_thresh
  occluders-push-seed-rule   the same with the seed's pushing rule: t_high on other objects
  largest-first-push         the seed's policy with pushing

    PYTHONPATH=build/python python3 examples/python/occluders_ablation.py --out out/occ_ablation \\
        --simulator seed --num-objects 15 --heaps 200 --jobs 2

then `mechsearch study report out/occ_ablation --out out/occ_ablation/report`.
"""

import mechsearch
from memory_ablation import recent_failures, run_ablation


def failed_grasps_wait(obs, labels):
    """Largest-First + Memory's rule: grasps that failed since the scene last changed wait."""
    failures = recent_failures(obs)
    return sorted(labels, key=lambda l: failures.get(l, 0))  # stable: ties keep the order


def occluders_policy(name, memory=True, near=True, pushes=False):
    """Occluders-First with the given ideas on or off (pushes: with the seed's t_high rule)."""

    def prioritize(obs):
        labels = mechsearch.occluders_first_order(obs, near=near)
        return failed_grasps_wait(obs, labels) if memory else labels

    prioritize.policy_name = name
    prioritize.pushes = pushes
    return prioritize


def main():
    run_ablation(__doc__.splitlines()[0], [
        "largest-first", "largest-first-memory", "occluders-first",
        occluders_policy("occluders-no-memory", memory=False),
        occluders_policy("occluders-no-near", near=False),
        "occluders-first-push",
        occluders_policy("occluders-push-seed-rule", pushes=True),
        "largest-first-push",
    ], default_simulator="seed")


if __name__ == "__main__":
    main()
