"""What driving mechsearch from Python costs: Largest-First on the same heaps three ways.

  cpp-bench   mechsearch.bench("largest-first"): the C++ study runner, C++ policy
  py-bench    mechsearch.bench(f): the study runner calling a Python priority function
  py-env      SearchEnv, with Largest-First and the seed's rule written in Python
              (examples/python/largest_first.py) over the C++ planners

Each round runs the three in turn (the order rotating), one worker, on the same heaps; the
medians over rounds and each Python way's ratio to cpp-bench are printed and written as JSON.
The trials are checked equal (py-env against cpp-bench), so the same work is timed.

    PYTHONPATH=build/python python3 python/benchmarks/env_overhead.py --num-objects 15 \\
        --heaps 10 --rounds 3 --json overhead.json
"""

import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import mechsearch

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python"))
from largest_first import largest_first_priority, run_episode  # noqa: E402


def strip(t):
    t = {k: v for k, v in t.items() if k not in ("wall_s", "heap_s", "policy")}
    t["actions"] = [{k: v for k, v in a.items()
                     if k not in ("plan_ms", "render_ms", "execute_ms", "perceive_ms", "phase_ms")}
                    for a in t["actions"]]
    return t


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=15)
    parser.add_argument("--heaps", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--objects", default=None, help="object set folder (default: built-in)")
    parser.add_argument("--json", default=None, help="write the figures here")
    args = parser.parse_args()
    objects = mechsearch.builtin_objects() if args.objects is None else \
        mechsearch.ObjectSet(args.objects)
    n, heaps = args.num_objects, args.heaps
    largest_first_priority.policy_name = "py-largest-first"

    def cpp_bench(tmp):
        mechsearch.bench("largest-first", os.path.join(tmp, "cpp"), num_objects=n, heaps=heaps,
                         objects=objects, progress=False)
        return mechsearch.read_trials(os.path.join(tmp, "cpp", "trials.jsonl"))

    def py_bench(tmp):
        mechsearch.bench(largest_first_priority, os.path.join(tmp, "py"), num_objects=n,
                         heaps=heaps, objects=objects, progress=False)
        return mechsearch.read_trials(os.path.join(tmp, "py", "trials.jsonl"))

    def py_env(tmp):
        env = mechsearch.SearchEnv(num_objects=n, objects=objects, rgb=False)
        return [run_episode(env, i) for i in range(heaps)]

    ways = {"cpp-bench": cpp_bench, "py-bench": py_bench, "py-env": py_env}
    times = {w: [] for w in ways}
    actions = {}
    for r in range(args.rounds):
        order = list(ways)[r % 3:] + list(ways)[:r % 3]
        with tempfile.TemporaryDirectory() as tmp:
            trials = {}
            for w in order:
                start = time.perf_counter()
                trials[w] = ways[w](tmp)
                times[w].append(time.perf_counter() - start)
            cpp = sorted(trials["cpp-bench"], key=lambda t: t["heap_index"])
            if [strip(t) for t in cpp] != [strip(t) for t in trials["py-env"]]:
                sys.exit("py-env's trials differ from cpp-bench's: the comparison is void")
            actions = {w: sum(t["num_actions"] for t in ts) for w, ts in trials.items()}
        print(f"round {r + 1}: " + ", ".join(f"{w} {times[w][-1]:.2f} s" for w in order),
              flush=True)
    med = {w: statistics.median(v) for w, v in times.items()}
    out = {
        "num_objects": n, "heaps": heaps, "rounds": args.rounds, "workers": 1,
        "code_version": mechsearch.__version__, "actions": actions,
        "seconds": times, "median_s": med,
        "ratio_to_cpp_bench": {w: med[w] / med["cpp-bench"] for w in ways},
        # py-bench draws its trials from another policy name: compare it per action
        "median_s_per_action": {w: med[w] / actions[w] for w in ways},
    }
    for w in ways:
        print(f"{w:10s} median {med[w]:7.2f} s  ({out['ratio_to_cpp_bench'][w]:.3f}x cpp-bench), "
              f"{actions[w]} actions, {1000 * out['median_s_per_action'][w]:.1f} ms per action")
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(out, f, indent=2)
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    main()
