"""The rest of the core: object sets, heaps as arrays, the planners on given images, bench."""

import os
import subprocess
import sys

import numpy as np
import pytest

import mechsearch
from conftest import outcome


def test_an_object_set_lists_its_objects(objects):
    assert len(objects) == 40
    assert len(objects.names) == 40 and objects.names == sorted(objects.names)
    assert {s["family"] for s in objects.summaries} >= {"box", "cylinder"}
    assert objects.content_hash() == mechsearch.ObjectSet(objects.dir).content_hash()
    with pytest.raises(RuntimeError):
        mechsearch.ObjectSet("/nonexistent/set")


def test_a_heap_renders_to_arrays(objects):
    renderer = mechsearch.Renderer()
    heap = mechsearch.generate_heap(6, seed=5, objects=objects, renderer=renderer)
    info = heap.info
    assert len(info["objects"]) == 6 and 0 <= info["target"] < 6
    images = heap.render(renderer, rgb=True, amodal=True)
    assert images["depth"].dtype == np.float32
    assert images["modal"].dtype == np.uint16
    assert images["rgb"].shape[2] == 3
    assert images["amodal"].shape == (6,) + images["depth"].shape
    # a visible object's modal pixels lie inside its amodal mask
    for k, o in enumerate(info["objects"]):
        modal = images["modal"] == k + 1
        assert not np.any(modal & (images["amodal"][k] == 0))
        assert modal.sum() == o["modal_pixels"]
    # the same seed, the same heap
    again = mechsearch.generate_heap(6, seed=5, objects=objects, renderer=renderer)
    assert np.array_equal(again.render(renderer, rgb=False)["depth"], images["depth"])
    with pytest.raises(ValueError):
        mechsearch.generate_heap(0, seed=5, objects=objects, renderer=renderer)


def test_the_planners_run_on_a_given_depth_and_mask(objects):
    renderer = mechsearch.Renderer()
    heap = mechsearch.generate_heap(6, seed=5, objects=objects, renderer=renderer)
    images = heap.render(renderer, rgb=False)
    label = int(np.argmax(np.bincount(images["modal"].ravel())[1:]) + 1)
    mask = (images["modal"] == label).astype(np.uint8) * 255
    a = mechsearch.plan("suction", images["depth"], mask, seed=1)
    assert a["valid"], a["reason"]
    assert 0.0 <= a["quality"] <= 1.0
    assert mechsearch.plan("suction", images["depth"], mask, seed=1) == a  # deterministic
    push = mechsearch.plan("push", images["depth"], mask, seed=1)
    assert "end" in push
    # bad inputs name themselves
    with pytest.raises(ValueError, match="mask"):
        mechsearch.plan("suction", images["depth"], mask[:10], seed=1)
    nan = images["depth"].copy()
    nan[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        mechsearch.plan("suction", nan, mask)
    with pytest.raises(ValueError, match="depth"):
        mechsearch.plan("suction", images["depth"].astype(np.uint8), mask)
    with pytest.raises(ValueError):
        mechsearch.plan("lasso", images["depth"], mask)


def test_the_cpp_policies_are_listed_the_seeds_five_first():
    names = [p["name"] for p in mechsearch.policies()]
    assert names == ["random", "preempted-random", "preempted-random-push", "largest-first",
                     "largest-first-push", "largest-first-memory", "largest-first-memory-push",
                     "occluders-first", "occluders-first-push"]
    assert [p["pushes"] for p in mechsearch.policies()] == [False, False, True, False, True,
                                                             False, True, False, True]
    assert [p["seed"] for p in mechsearch.policies()] == [True] * 5 + [False] * 4


def priority_by_label(obs):
    """Highest label first (a policy unlike the built-in ones)."""
    return sorted({int(l) for l in np.unique(obs["labels"]) if l > 0}, reverse=True)


def test_bench_runs_a_python_policy_beside_a_cpp_one_on_the_same_heaps(objects, tmp_path):
    run = tmp_path / "run"
    r = mechsearch.bench(["largest-first", priority_by_label], run, num_objects=6, heaps=3,
                         objects=objects, progress=False)
    assert r["trials_run"] == 6 and r["heaps_failed"] == 0
    trials = mechsearch.read_trials(str(run / "trials.jsonl"))
    assert sorted({t["policy"] for t in trials}) == ["largest-first", "priority_by_label"]
    # the same heaps for both policies
    seeds = {}
    for t in trials:
        seeds.setdefault(t["heap_index"], set()).add(t["heap_seed"])
    assert all(len(s) == 1 for s in seeds.values())
    # the same trials with two workers, and resume runs nothing twice
    r2 = mechsearch.bench(["largest-first", priority_by_label], tmp_path / "run2", num_objects=6,
                          heaps=3, objects=objects, jobs=2, progress=False)
    by_key = lambda ts: {(t["heap_index"], t["policy"]): outcome(t) for t in ts}
    assert by_key(mechsearch.read_trials(str(tmp_path / "run2" / "trials.jsonl"))) == by_key(trials)
    again = mechsearch.bench(["largest-first", priority_by_label], run, num_objects=6, heaps=3,
                             objects=objects, resume=True, progress=False)
    assert again["trials_run"] == 0 and again["trials_skipped"] == 6
    # a folder with trials and no resume: refused in this function's words
    with pytest.raises(RuntimeError, match="resume=True"):
        mechsearch.bench("largest-first", run, num_objects=6, heaps=3, objects=objects,
                         progress=False)


def test_a_policy_that_raises_stops_the_study_naming_it(objects, tmp_path):
    def broken(obs):
        raise KeyError("no such thing")

    with pytest.raises(RuntimeError, match="broken"):
        mechsearch.bench(broken, tmp_path / "run", num_objects=6, heaps=2, objects=objects,
                         progress=False)

    def not_a_list(obs):
        return "label 1"

    with pytest.raises(RuntimeError, match="list of labels"):
        mechsearch.bench(not_a_list, tmp_path / "run2", num_objects=6, heaps=1, objects=objects,
                         progress=False)


def test_import_meshes_isolates_each_file(tmp_path):
    cube = tmp_path / "cube.obj"
    v = [(x, y, z) for x in (0, 0.06) for y in (0, 0.04) for z in (0, 0.03)]
    faces = [(1, 3, 4, 2), (5, 6, 8, 7), (1, 2, 6, 5), (3, 7, 8, 4), (1, 5, 7, 3), (2, 4, 8, 6)]
    cube.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) +
                    "".join("f " + " ".join(map(str, f)) + "\n" for f in faces))
    junk = tmp_path / "junk.obj"
    junk.write_text("this is not a mesh\n")
    reports = mechsearch.import_meshes([cube, junk], tmp_path / "set")
    assert [r["ok"] for r in reports] == [True, False]
    assert reports[1]["error"]
    s = mechsearch.ObjectSet(tmp_path / "set")
    assert len(s) == 1


def test_gymnasium_registration_when_importable(tmp_path):
    # a stand-in gymnasium (it is not a Debian package) records what registers with it
    fake = tmp_path / "gymnasium"
    fake.mkdir()
    (fake / "__init__.py").write_text(
        "registry = {}\n"
        "class Env:\n    pass\n"
        "def register(id, entry_point):\n    registry[id] = entry_point\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ["PYTHONPATH"]]))
    out = subprocess.run(
        [sys.executable, "-c",
         "import gymnasium, mechsearch, mechsearch.env as e; "
         "print(gymnasium.registry['mechsearch/Search-v0'], issubclass(e.SearchEnv, gymnasium.Env))"],
        env=env, capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["mechsearch.env:SearchEnv", "True"]


def overhead_observation(target_label):
    """Four boxes seen from 0.8 m straight above (the C++ test's scene): 1 the target, 2 on its
    right edge and higher, 3 touching its left edge and lower, 4 the largest, far away."""
    labels = np.zeros((384, 512), np.uint16)
    depth = np.full((384, 512), 0.8, np.float32)
    boxes = [((200, 150, 60, 60), 0.04), ((245, 160, 40, 30), 0.08),
             ((160, 150, 38, 60), 0.02), ((380, 250, 100, 100), 0.03)]
    for k, ((x, y, w, h), height) in enumerate(boxes):
        labels[y:y + h, x:x + w] = k + 1
        depth[y:y + h, x:x + w] = 0.8 - height
    intrinsics = np.array([[552.5, 0, 255.5], [0, 552.5, 191.5], [0, 0, 1]])
    pose = np.array([[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 0.8], [0, 0, 0, 1]], float)
    return {"depth": depth, "labels": labels, "intrinsics": intrinsics, "camera_pose": pose,
            "target_label": target_label}


def test_occluders_first_order_is_the_cpp_policys_order():
    obs = overhead_observation(1)
    assert mechsearch.occluders_first_order(obs) == [1, 2, 3, 4]
    assert mechsearch.occluders_first_order(obs, near=False) == [1, 2, 4, 3]
    # the target hidden: Largest-First's order (box 1 is now an object like the others)
    assert mechsearch.occluders_first_order(overhead_observation(0)) == [4, 1, 3, 2]
    with pytest.raises(ValueError):
        mechsearch.occluders_first_order(dict(obs, depth=obs["depth"][:10]))
    with pytest.raises(ValueError):
        mechsearch.occluders_first_order({k: v for k, v in obs.items() if k != "labels"})
    with pytest.raises(ValueError):
        mechsearch.occluders_first_order(obs, radius=0)
