"""The study scripts in tools/study and `mechsearch study compare` from Python: figures from
trial lines, refusals of runs that are not of the same heaps."""

import json
import math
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


DOCS = os.path.join(os.path.dirname(__file__), "..", "..", "docs")


def committed_run(path, name):
    """a committed study's trials (docs/physical_mode/NAME/trials.jsonl.zst) as a run folder"""
    os.makedirs(path, exist_ok=True)
    with open(os.path.join(path, "trials.jsonl"), "wb") as f:
        subprocess.run(["zstd", "-dcq", os.path.join(DOCS, "physical_mode", name,
                                                     "trials.jsonl.zst")], stdout=f, check=True)
    return str(path)


def test_compare_in_python_equals_the_command_and_the_trials(tmp_path):
    import mechsearch
    before = committed_run(tmp_path / "before", "study_before")
    after = committed_run(tmp_path / "after", "study_after")
    out = subprocess.run([os.environ["MECHSEARCH_CLI"], "study", "compare", before, after,
                          "--json", str(tmp_path / "c.json")], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    command = json.load(open(tmp_path / "c.json"))
    assert mechsearch.compare_studies([before], [after]) == command
    # each row from the trial lines by hand: rates, discordant pairs, McNemar's p
    lines = {}
    for side, folder in (("a", before), ("b", after)):
        for line in open(os.path.join(folder, "trials.jsonl")):
            t = json.loads(line)
            lines[(side, t["num_objects"], t["policy"], t["heap_index"])] = t
    for row in command["rows"]:
        n, policy = row["num_objects"], row["a"]["policy"]
        heaps = [h for (s, m, p, h) in lines if s == "a" and m == n and p == policy
                 and ("b", n, policy, h) in lines]
        a = [lines[("a", n, policy, h)]["success"] for h in heaps]
        b = [lines[("b", n, policy, h)]["success"] for h in heaps]
        assert row["a"]["trials"] == len(heaps)
        assert abs(row["a"]["success_rate"] - sum(a) / len(a)) < 1e-12
        assert abs(row["success_difference"]["difference"] - (sum(b) - sum(a)) / len(a)) < 1e-12
        only_a = sum(x and not y for x, y in zip(a, b))
        only_b = sum(y and not x for x, y in zip(a, b))
        k, m = min(only_a, only_b), only_a + only_b
        p = min(1.0, 2 * sum(math.comb(m, i) for i in range(k + 1)) / 2 ** m) if m else 1.0
        assert abs(row["success_difference"]["p_value"] - p) < 1e-9
        assert row["both_solve"] == sum(x and y for x, y in zip(a, b))
    assert "identical action for action" in out.stdout


def test_compare_refuses_a_trial_twice_on_one_side_and_a_missing_run(tmp_path):
    before = committed_run(tmp_path / "before", "study_before")
    twice = committed_run(tmp_path / "twice", "study_before")
    out = subprocess.run([os.environ["MECHSEARCH_CLI"], "study", "compare", before, before,
                          "--a-also", twice], capture_output=True, text=True, timeout=120)
    assert out.returncode != 0 and "is also in" in out.stderr
    out = subprocess.run([os.environ["MECHSEARCH_CLI"], "study", "compare", before,
                          str(tmp_path / "missing")], capture_output=True, text=True, timeout=60)
    assert out.returncode != 0 and "missing" in out.stderr


def test_statistics_match_known_values():
    from mechsearch import statistics
    low, high = statistics.wilson_interval(8, 10)
    assert abs(low - 0.4902) < 1e-4 and abs(high - 0.9433) < 1e-4
    assert abs(statistics.mcnemar_exact_p(1, 9) - 22 / 1024) < 1e-12
    d = statistics.paired_difference([1, 2, 3], [2, 4, 6])
    assert d["difference"] == 2 and abs(d["se"] - 1 / math.sqrt(3)) < 1e-12
    assert statistics.within_noise(0.01, 0.01) and not statistics.within_noise(0.03, 0.01)


def budget(*args):
    return subprocess.run([sys.executable, os.path.join(TOOLS, "budget.py"), *args],
                          capture_output=True, text=True, timeout=60)


def timed_trial(policy, heap, wall_s, heap_s, actions):
    t = trial(policy, heap, len(actions))
    t.update({"wall_s": wall_s, "heap_s": heap_s,
              "actions": [{"execute_ms": e, "render_ms": r, "plan_ms": p} for e, r, p in actions]})
    return t


def test_budget_shares_a_heap_between_its_trials_and_sets_the_target_against_them(tmp_path):
    # heap 0: generated in 1 s, two trials; each 0.5 s of wall, 0.3 s executing, 0.1 rendering,
    # 0.05 planning: 0.5 s of heap, 0.3, 0.1, 0.05 and 0.05 of the rest per trial
    run = run_folder(tmp_path / "run", [
        timed_trial("random", 0, 0.5, 1.0, [(200, 60, 30), (100, 40, 20)]),
        timed_trial("largest-first", 0, 0.5, 1.0, [(300, 100, 50)]),
    ])
    # 1 trial in 1/60 min on 2 workers: 2 worker-seconds per trial allowed
    out = budget(run, "--workers", "2", "--target-minutes", str(1 / 60), "--target-trials", "1",
                 "--json", str(tmp_path / "b.json"))
    assert out.returncode == 0, out.stderr
    rows = {r["num_objects"]: r for r in json.load(open(tmp_path / "b.json"))["rows"]}
    r = rows[15]
    assert r["trials"] == 2 and abs(r["actions_per_trial"] - 1.5) < 1e-12
    for part, want in (("heap", 0.5), ("execute", 0.3), ("render", 0.1), ("plan", 0.05),
                       ("other", 0.05)):
        assert abs(r[part + "_s"] - want) < 1e-12, part
    assert abs(r["worker_s_per_trial"] - 1.0) < 1e-12
    assert abs(r["trials_per_s_on_workers"] - 2.0) < 1e-12
    assert abs(r["target_worker_s_per_trial"] - 2.0) < 1e-12
    assert abs(r["over_target"] - 0.5) < 1e-12
    assert abs(r["execute_s_allowed"] - 1.3) < 1e-12
    assert rows["all"]["trials"] == 2


def test_budget_refuses_trials_without_timings_and_a_missing_run(tmp_path):
    run = run_folder(tmp_path / "run", [trial("random", 0, 3)])
    out = budget(run)
    assert out.returncode != 0 and "without wall_s" in out.stderr
    out = budget(str(tmp_path / "missing"))
    assert out.returncode != 0 and "missing" in out.stderr


EVAL_TOOLS = os.path.join(os.path.dirname(__file__), "..", "..", "tools", "evaluation", "scripts")


def test_grasp_diagnosis_tabulates_outcomes_with_their_loads_and_intervals(tmp_path):
    seal = {"limit": "none", "binding": "vacuum", "utilisation": 0.3, "pull_n": 1.0,
            "shear_n": 0.1, "bending_nm": 0.01, "torsion_nm": 0.0, "lever_m": 0.002,
            "tilt_rad": 0.01, "weight_n": 1.0, "neighbours": 0, "neighbour_force_n": 0.0,
            "penetration_m": 0.0, "lift_height_m": 0.1}
    broke = dict(seal, limit="bending", pull_n=3.0, neighbours=2, neighbour_force_n=4.0)

    def t(q, ok, s, fam="box", reason=""):
        return {"primitive": "suction", "planned": True, "quality": q, "success": ok,
                "reason": reason, "seal": s, "object_family": fam}
    trials = [t(0.9, True, seal), t(0.8, True, seal), t(0.2, False, broke, "ring",
              "suction: the seal broke during the lift (bending)"),
              t(0.1, False, None, "ring", "suction: no seal (the surface under the cup is not flat)")]
    run = tmp_path / "eval.json"
    run.write_text(json.dumps({"heaps": 2, "num_objects": 15, "trials": trials}))
    out = subprocess.run([sys.executable, os.path.join(EVAL_TOOLS, "grasp_diagnosis.py"), str(run),
                          "--json", str(tmp_path / "d.json")], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr
    s = json.load(open(tmp_path / "d.json"))[0]["primitives"]["suction"]
    assert s["planned"] == 4 and s["succeeded"] == 2
    assert abs(s["roc_auc"] - 1.0) < 1e-12  # every success scored above every failure
    # Wilson's interval of 2 in 4: [0.150, 0.850]
    assert abs(s["rate_ci95"][0] - 0.1500) < 1e-3 and abs(s["rate_ci95"][1] - 0.8500) < 1e-3
    rows = {o["outcome"]: o for o in s["outcomes"]}
    assert rows["held"]["grasps"] == 2
    assert rows["seal broke: bending"]["with_neighbours"] == 1.0
    assert rows["seal broke: bending"]["pull_over_weight"] == 3.0
    assert rows["no seal (the surface under the cup is not flat)"]["grasps"] == 1
    classes = {c["class"]: c for c in s["classes"]}
    assert classes["basic"]["rate"] == 1.0 and classes["adversarial"]["rate"] == 0.0
    bad = subprocess.run([sys.executable, os.path.join(EVAL_TOOLS, "grasp_diagnosis.py"),
                          str(tmp_path / "missing.json")], capture_output=True, text=True, timeout=60)
    assert bad.returncode != 0 and "missing.json" in bad.stderr


def test_step_limit_diagnosis_classes_the_retried_object_by_its_mass(tmp_path):
    """two real heaps of 15: the retried object's class follows the payload given, and the
    split by the heaviest object counts every trial once"""
    cli = os.environ["MECHSEARCH_CLI"]
    masses = {}
    for row in subprocess.run([cli, "objects", "list"], capture_output=True, text=True,
                              check=True).stdout.splitlines()[1:]:
        cols = row.split()
        if len(cols) == 6:
            masses[cols[0]] = float(cols[2])

    def failing(policy, seed, obj, target, end="step_limit"):
        a = {"object": obj, "success": False, "primitive": "suction",
             "reason": "suction: the seal broke during the lift (vacuum)"}
        return {"policy": policy, "num_objects": 15, "heap_index": seed, "heap_seed": seed,
                "num_actions": 3, "success": False, "end": end, "target": target,
                "actions": [a, a, dict(a, object=target)]}
    run = run_folder(tmp_path / "run", [failing("random", 3, 1, 0), failing("random", 4, 0, 0),
                                        failing("largest-first", 3, 2, 5, end="no_action")])
    script = os.path.join(EVAL_TOOLS, "step_limit_diagnosis.py")
    work = str(tmp_path / "heaps")

    def diagnose(payload):
        out = subprocess.run([sys.executable, script, run, "--work", work, "--mechsearch", cli,
                              "--payload", str(payload), "--json", str(tmp_path / "d.json")],
                             capture_output=True, text=True, timeout=300)
        assert out.returncode == 0, out.stderr
        return json.load(open(tmp_path / "d.json"))
    light = diagnose(1000.0)
    heap3 = json.load(open(os.path.join(work, "n15", "3", "heap.json")))
    retried = masses[[o["name"] if isinstance(o, dict) else o for o in heap3["objects"]][1]]
    kinds = light["step_limit_by_most_failed_object"]["random"]
    # heap 4's trial retried its target; heap 3's retried object 1
    assert kinds.get("the target") == 1
    expected = "heavier than the vacuum holds" if retried > 10.6 / 9.81 else "within the payload"
    assert kinds.get(expected) == 1
    assert "largest-first" not in light["step_limit_by_most_failed_object"] or \
        not light["step_limit_by_most_failed_object"]["largest-first"]
    # every heap is "without" at 1000 kg and "with" at 0 kg
    split = light["by_heaviest_object"]["random"]
    assert split["without"]["success"]["n"] == 2 and "with" not in split
    heavy = diagnose(0.0)
    kinds = heavy["step_limit_by_most_failed_object"]["random"]
    expected = "heavier than the vacuum holds" if retried > 10.6 / 9.81 else "heavier than the payload"
    assert kinds.get(expected) == 1
    assert heavy["by_heaviest_object"]["random"]["with"]["step_limit"]["k"] == 2
    assert heavy["heaps_with_an_object_over_the_payload"] == 2


def without_times(value):
    """figures without what depends on the clock"""
    if isinstance(value, dict):
        return {k: without_times(v) for k, v in value.items()
                if k != "wall_s"
                and not any(t in k for t in ("_ms", "per_s", "_s_per", "fps", "seconds"))}
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value


def test_the_measuring_commands_in_python_give_the_commands_figures(objects, tmp_path):
    import mechsearch
    cli = os.environ["MECHSEARCH_CLI"]
    runs = [
        (mechsearch.heap_stats, dict(sizes=[5], heaps=3, seed=2),
         ["heap-stats", "--num-objects", "5", "--heaps", "3", "--seed", "2", "--jobs", "1"]),
        (mechsearch.perception_eval, dict(sizes=[5], heaps=2, k=2, k_tilted=0, search_views=1),
         ["eval", "perception", "--num-objects", "5", "--heaps", "2", "--k", "2",
          "--k-tilted", "0", "--search-views", "1", "--jobs", "1"]),
        (mechsearch.physics_sweep, dict(sizes=[5], heaps=2, only="friction 0.5"),
         ["physics-sweep", "--num-objects", "5", "--heaps", "2", "--only", "friction 0.5"]),
    ]
    for function, options, args in runs:
        figures = function(objects, **options)
        out = tmp_path / (args[0] + ".json")
        done = subprocess.run([cli] + args + ["--objects", str(objects.dir), "--json", str(out)],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        # the command's file adds its provenance (code version, configuration) to the figures
        command = without_times(json.load(open(out)))
        assert without_times(figures) == {k: v for k, v in command.items() if k in figures}, args[0]
        provenance = {"heaps_per_size", "seed", "objects", "config", "code_version"}
        assert set(command) - set(figures) <= provenance, args[0]
    # the tables' shares are a census of the set
    tables = mechsearch.grasp_tables(objects)
    assert tables["objects"] == len(objects)


def without_clock(value):
    """figures without what depends on the clock or on the process (its peak memory)"""
    if isinstance(value, dict):
        return {k: without_clock(v) for k, v in without_times(value).items()
                if not k.endswith("_s") and k != "ms" and "rss" not in k}
    if isinstance(value, list):
        return [without_clock(v) for v in value]
    return value


def test_the_running_commands_in_python_give_the_commands_figures(objects, tmp_path):
    """eval grasps, profile, rollout, the datasets and peer: the same figures (and files) from
    Python as from the command"""
    import mechsearch
    cli = os.environ["MECHSEARCH_CLI"]

    def command(args):
        done = subprocess.run([cli] + args + ["--objects", str(objects.dir)], capture_output=True,
                              text=True, timeout=300)
        assert done.returncode == 0, (args, done.stderr)
        return done

    runs = [
        (mechsearch.grasp_eval, dict(num_objects=5, heaps=2, objects_per_heap=2,
                                     primitives=["suction", "jaw", "push"]),
         ["eval", "grasps", "--num-objects", "5", "--heaps", "2", "--objects-per-heap", "2",
          "--primitive", "suction,jaw,push", "--jobs", "1"]),
        (mechsearch.profile, dict(num_objects=5, heaps=1),
         ["profile", "--num-objects", "5", "--heaps", "1"]),
    ]
    if hasattr(mechsearch, "peer"):
        runs.append((mechsearch.peer, dict(num_objects=5, heaps=2, seed=3),
                     ["peer", "--num-objects", "5", "--heaps", "2", "--seed", "3"]))
    for function, options, args in runs:
        figures = function(objects, **options)
        out = tmp_path / (args[0] + ".json")
        command(args + ["--json", str(out)])
        assert without_clock(figures) == without_clock(json.load(open(out))), args[0]
    # the summaries count the trials: planned and held per primitive
    figures = mechsearch.grasp_eval(objects, num_objects=5, heaps=2, objects_per_heap=2)
    for s in figures["primitives"]:
        mine = [t for t in figures["trials"] if t["primitive"] == s["primitive"]]
        assert s["planned"] == sum(t["planned"] for t in mine), s["primitive"]
        assert s["succeeded"] == sum(t["planned"] and t["success"] for t in mine), s["primitive"]
    assert {s["primitive"] for s in figures["primitives"]} == {"suction", "jaw", "push"}

    # rollout: the record returned is the trial.json the command writes
    record = mechsearch.rollout(objects, str(tmp_path / "py_rollout"), num_objects=5, heap=1)
    command(["rollout", "--num-objects", "5", "--heap", "1", "--out", str(tmp_path / "rollout")])
    written = json.load(open(tmp_path / "rollout" / "trial.json"))
    assert without_clock(record) == without_clock(written)
    assert os.path.exists(tmp_path / "py_rollout" / "trial.json")

    # dataset generate, verify and merge: the figures and the same annotation bytes
    py_dir, cli_dir = tmp_path / "py_dataset", tmp_path / "dataset"
    figures = mechsearch.dataset_generate(objects, str(py_dir), heaps=2, views=2, min_objects=4,
                                          max_objects=5)
    command(["dataset", "generate", "--heaps", "2", "--views", "2", "--num-objects", "4-5",
             "--jobs", "1", "--out", str(cli_dir), "--json", str(tmp_path / "dataset.json")])
    assert without_clock(figures) == without_clock(json.load(open(tmp_path / "dataset.json")))
    assert figures["images"] == 4 and figures["global_files_written"]
    for name in ("coco/instances_train.json", "camera.json"):
        assert (py_dir / name).read_bytes() == (cli_dir / name).read_bytes(), name
    report = mechsearch.dataset_verify(str(py_dir))
    assert report["ok"] and report["images"] == 4 and report["problems"] == []
    merged = mechsearch.dataset_merge([str(py_dir), str(cli_dir)], str(tmp_path / "merged"))
    assert merged["written"] and merged["scenes"] == 2 and merged["missing"] == 0
