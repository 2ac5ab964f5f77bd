"""The examples: the Python Largest-First gives the C++ one's trials; each example runs."""

import os
import subprocess
import sys

import pytest

import mechsearch
from conftest import EXAMPLES, outcome
from largest_first import largest_first_priority, run_episode


@pytest.mark.parametrize("simulator", ["physical", "seed"])
def test_python_largest_first_gives_the_cpp_trials_on_the_same_heaps(objects, tmp_path, simulator):
    mechsearch.bench("largest-first", tmp_path / "cpp", num_objects=6, heaps=3, objects=objects,
                     config={"trial": {"simulator": simulator}}, progress=False)
    cpp = {t["heap_index"]: t for t in mechsearch.read_trials(str(tmp_path / "cpp/trials.jsonl"))}
    env = mechsearch.SearchEnv(num_objects=6, objects=objects, simulator=simulator, rgb=False)
    actions = 0
    for i in range(3):
        python = run_episode(env, i)
        assert outcome(python) == outcome(cpp[i]), f"heap {i}"
        actions += python["num_actions"]
    assert actions > 3  # not only one-action trials


def test_the_same_python_priority_through_bench_and_through_the_env(objects, tmp_path):
    largest_first_priority.policy_name = "py-largest-first"
    mechsearch.bench(largest_first_priority, tmp_path / "run", num_objects=6, heaps=2,
                     objects=objects, progress=False)
    bench = {t["heap_index"]: t for t in mechsearch.read_trials(str(tmp_path / "run/trials.jsonl"))}
    env = mechsearch.SearchEnv(num_objects=6, objects=objects, rgb=False)
    for i in range(2):
        assert outcome(run_episode(env, i, "py-largest-first")) == outcome(bench[i])


def test_the_python_memory_policy_gives_the_cpp_trials(objects, tmp_path):
    from largest_first import seed_rule
    from memory_ablation import memory_policy

    mechsearch.bench("largest-first-memory", tmp_path / "cpp", num_objects=8, heaps=3,
                     objects=objects, progress=False)
    cpp = {t["heap_index"]: t for t in mechsearch.read_trials(str(tmp_path / "cpp/trials.jsonl"))}
    prioritize = memory_policy("python-memory")
    env = mechsearch.SearchEnv(num_objects=8, objects=objects, rgb=False)
    remembered = 0
    for i in range(3):
        obs, info = env.reset(options={"heap_index": i, "policy": "largest-first-memory"})
        while obs is not None:
            obs["history"] = env.history
            remembered += any(not a["success"] for a in env.history)
            obs, _, terminated, truncated, info = env.step(seed_rule(env, obs, prioritize(obs)))
            if terminated or truncated:
                break
        assert outcome(info["trial"]) == outcome(cpp[i]), f"heap {i}"
    assert remembered > 0  # the memory was used


def test_the_python_occluders_first_gives_the_cpp_trials(objects, tmp_path):
    from occluders_ablation import occluders_policy

    python = occluders_policy("python-occluders-first")
    mechsearch.bench(["occluders-first", python], tmp_path / "run", num_objects=10, heaps=3,
                     objects=objects, config={"trial": {"simulator": "seed"}}, progress=False)
    trials = mechsearch.read_trials(str(tmp_path / "run/trials.jsonl"))
    by = {(t["policy"], t["heap_index"]): t for t in trials}
    for i in range(3):
        a, b = (outcome(by[(p, i)]) for p in ("python-occluders-first", "occluders-first"))
        assert dict(a, policy=None) == dict(b, policy=None), f"heap {i}"
    # the trials are not all alike: its order did something
    assert sum(by[("occluders-first", i)]["num_actions"] for i in range(3)) > 3


@pytest.mark.parametrize("script,args", [
    ("memory_ablation.py", ["--heaps", "1", "--num-objects", "5", "--jobs", "1"]),
    ("occluders_ablation.py", ["--heaps", "1", "--num-objects", "5", "--jobs", "1"]),
    ("random_policy.py", ["--episodes", "1", "--num-objects", "5"]),
    ("largest_first.py", ["--heaps", "1", "--num-objects", "5"]),
    ("rollout_frames.py", ["--num-objects", "5"]),
])
def test_each_example_runs(objects, tmp_path, script, args):
    extra = (["--out", str(tmp_path / "frames")] if script == "rollout_frames.py" else
             ["--out", str(tmp_path / "run")] if script.endswith("_ablation.py") else [])
    out = subprocess.run([sys.executable, os.path.join(EXAMPLES, script), "--objects",
                          str(objects.dir)] + args + extra, capture_output=True, text=True,
                         timeout=300, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    trials = {"memory_ablation.py": "4 trials run", "occluders_ablation.py": "8 trials run"}
    assert trials.get(script, "actions") in out.stdout
    if script == "rollout_frames.py":
        frames = sorted(os.listdir(tmp_path / "frames"))
        assert frames and all(f.endswith(".png") for f in frames)


def test_the_readme_session_runs_as_shown():
    readme = open(os.path.join(EXAMPLES, "..", "..", "README.md")).read()
    section = readme[readme.index("## Python"):]
    block = section[section.index("```sh"):]
    block = block[:block.index("```\n", 5)]
    code = block[block.index("-c '") + 4:block.rindex("'")]
    assert len(code.strip().splitlines()) == 5
    # the built-in set, made into this suite's cache on first use
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=600, env=dict(os.environ))
    assert out.returncode == 0, out.stderr
    shown = section[section.index("prints `") + 8:]
    assert out.stdout.strip() == shown[:shown.index("`")]
