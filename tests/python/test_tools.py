"""The study scripts in tools/study: figures from hand-made trial lines, refusals of runs that
are not of the same heaps."""

import json
import os
import subprocess
import sys

TOOLS = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "study")


def run_folder(path, trials):
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "trials.jsonl"), "w") as f:
        for t in trials:
            f.write(json.dumps(t) + "\n")
    return str(path)


def trial(policy, heap, actions, success=True, seed=None):
    return {"policy": policy, "num_objects": 15, "heap_index": heap, "num_actions": actions,
            "success": success, "end": "success" if success else "no_action",
            "heap_seed": 1000 + heap if seed is None else seed, "actions": []}


def paired(*args):
    return subprocess.run([sys.executable, os.path.join(TOOLS, "paired.py"), *args],
                          capture_output=True, text=True, timeout=60)


def test_paired_compares_on_the_heaps_both_solve(tmp_path):
    # the baseline solves heaps 0-3 in 6 actions; the new policy 0-2 in 3, fails heap 3, solves 4
    a = run_folder(tmp_path / "a", [trial("largest-first", h, 6) for h in range(4)] +
                   [trial("largest-first", 4, 30, success=False)])
    b = run_folder(tmp_path / "b", [trial("new", h, 3) for h in range(3)] +
                   [trial("new", 3, 30, success=False), trial("new", 4, 9)])
    out = paired(a, b, "--json", str(tmp_path / "p.json"))
    assert out.returncode == 0, out.stderr
    rows = {r["policy"]: r for r in json.load(open(tmp_path / "p.json"))["rows"]}
    new = rows["new"]
    assert new["trials"] == 5 and abs(new["success_rate"] - 0.8) < 1e-12
    assert new["both_solve"] == 3
    assert new["mean_actions_on_both"] == 3 and new["baseline_mean_actions_on_both"] == 6
    assert abs(new["ratio_on_both"] - 0.5) < 1e-12
    assert abs(new["mean_actions"] - 4.5) < 1e-12  # (3 + 3 + 3 + 9) / 4 over its own successes
    assert abs(new["within_5"] - 0.6) < 1e-12 and abs(new["within_10"] - 0.8) < 1e-12
    assert "both_solve" not in rows["largest-first"]


def test_paired_refuses_a_trial_twice_and_a_heap_of_another_seed(tmp_path):
    a = run_folder(tmp_path / "a", [trial("largest-first", 0, 6)])
    twice = run_folder(tmp_path / "twice", [trial("largest-first", 0, 5)])
    other = run_folder(tmp_path / "other", [trial("new", 0, 3, seed=7)])
    out = paired(a, twice)
    assert out.returncode != 0 and "already in" in out.stderr
    out = paired(a, other)
    assert out.returncode != 0 and "another seed" in out.stderr
    out = paired(str(tmp_path / "missing"))
    assert out.returncode != 0 and "missing" in out.stderr
