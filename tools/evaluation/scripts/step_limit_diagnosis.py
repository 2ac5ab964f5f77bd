#!/usr/bin/env python3
"""Why physical trials end at the step limit, and how success depends on the heaviest object.

Reads a study run folder (trials.jsonl or trials.jsonl.zst). For every trial that ended at the
step limit it finds the object the policy failed on most often and classes it by its mass
against the robot: heavier than the cup's vacuum force can hold (--vacuum-force, default
10.6 N: 60 kPa over the 15 mm cup), heavier than the robot's payload (--payload, default 0.5
kg: an ABB YuMi arm), lighter (so held down by its neighbours), or the target itself. Then it
splits every policy's success and step-limit share by whether the heap holds an object heavier
than the payload. Rates carry their exact (Clopper-Pearson) 95% intervals, from
mechsearch.statistics.

A heap's objects come from `mechsearch heap --seed S` (the trial's heap_seed; heaps are pure
functions of the seed and the configuration, so pass the run's --config if it changed the
heap; its heap.max_object_mass, if any, caps the masses as the run did). They are kept in
--work (by size and seed) so a second call reads them back: use one --work folder per
configuration.

usage: step_limit_diagnosis.py RUN_FOLDER [--work DIR] [--mechsearch PATH] [--config FILE]
                               [--objects SET] [--jobs N] [--json OUT] [--md OUT]
"""
import argparse
import collections
import concurrent.futures
import json
import os
import subprocess
import sys

try:
    from mechsearch.statistics import exact_interval
except ImportError as e:  # the compiled module: PYTHONPATH=build/python
    sys.exit(f"step_limit_diagnosis.py: needs the mechsearch Python module on PYTHONPATH ({e})")

GRAVITY = 9.81


def read_trials(folder):
    """the run's trial lines, from trials.jsonl or its zstd copy"""
    plain = os.path.join(folder, "trials.jsonl")
    packed = plain + ".zst"
    if os.path.exists(plain):
        text = open(plain, encoding="utf-8").read()
    elif os.path.exists(packed):
        text = subprocess.run(["zstd", "-dcq", packed], check=True, capture_output=True,
                              text=True).stdout
    else:
        sys.exit(f"{folder}: no trials.jsonl or trials.jsonl.zst")
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def object_masses(cli, objects):
    """name -> mass (kg) of every object of the set, from `mechsearch objects list`"""
    out = subprocess.run([cli, "objects", "list"] + ([objects] if objects else []), check=True,
                         capture_output=True, text=True).stdout.splitlines()
    header = out[0].split()
    name, mass = header.index("name"), header.index("mass_kg")
    rows = [r.split() for r in out[1:]]
    # the table's rows, not its closing "N objects in DIR" line
    return {r[name]: float(r[mass]) for r in rows if len(r) == len(header)}


def heap_objects(cli, size, seed, work, config, objects):
    """the object names of heap `seed` of `size` objects, in the trial's object order"""
    folder = os.path.join(work, f"n{size}", str(seed))
    file = os.path.join(folder, "heap.json")
    if not os.path.exists(file):
        cmd = [cli, "heap", "--num-objects", str(size), "--seed", str(seed), "--out", folder]
        if config:
            cmd += ["--config", config]
        if objects:
            cmd += ["--objects", objects]
        subprocess.run(cmd, check=True, capture_output=True)
    heap = json.load(open(file, encoding="utf-8"))
    return [o["name"] if isinstance(o, dict) else o for o in heap["objects"]]


def most_failed(trial):
    """the object failed on most often, how often, and the failures' reasons"""
    failed = [a for a in trial["actions"] if not a["success"]]
    if not failed:
        return None, 0, {}
    obj, count = collections.Counter(a["object"] for a in failed).most_common(1)[0]
    reasons = collections.Counter(a["reason"] for a in failed if a["object"] == obj)
    return obj, count, dict(reasons)


def rate(k, n):
    lo, hi = exact_interval(k, n) if n else (float("nan"), float("nan"))
    return {"k": k, "n": n, "rate": k / n if n else float("nan"), "lo": lo, "hi": hi}


def pct(r):
    return f"{100 * r['rate']:.1f}% [{100 * r['lo']:.1f}, {100 * r['hi']:.1f}] ({r['k']}/{r['n']})"


def diagnose(trials, names, mass, vacuum_kg, payload):
    classes = collections.defaultdict(collections.Counter)
    for t in trials:
        if t["end"] != "step_limit":
            continue
        obj, _, _ = most_failed(t)
        if obj is None:
            kind = "no failed action"
        elif obj == t["target"]:
            kind = "the target"
        else:
            m = mass[names[t["heap_seed"]][obj]]
            kind = ("heavier than the vacuum holds" if m > vacuum_kg else
                    "heavier than the payload" if m > payload else "within the payload")
        classes[t["policy"]][kind] += 1
    split = collections.defaultdict(lambda: collections.defaultdict(lambda: [0, 0, 0]))
    for t in trials:
        heavy = max(mass[n] for n in names[t["heap_seed"]]) > payload
        cell = split[t["policy"]]["with" if heavy else "without"]
        cell[0] += 1
        cell[1] += bool(t["success"])
        cell[2] += t["end"] == "step_limit"
    return classes, split


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run")
    ap.add_argument("--work", default="step_limit_heaps", help="folder for the heaps' files")
    ap.add_argument("--mechsearch", default=os.environ.get("MECHSEARCH_CLI", "mechsearch"))
    ap.add_argument("--config", help="the run's configuration file, where it changed the heaps")
    ap.add_argument("--objects", help="the run's object set (default: the built-in set)")
    ap.add_argument("--vacuum-force", type=float, default=10.6, help="N the cup holds")
    ap.add_argument("--payload", type=float, default=0.5, help="kg the robot carries")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--json")
    ap.add_argument("--md")
    a = ap.parse_args()
    trials = read_trials(a.run)
    if not trials:
        sys.exit(f"{a.run}: no trials")
    mass = object_masses(a.mechsearch, a.objects)
    # a run with heap.max_object_mass simulated its heavy objects lightened to it
    cap = 0.0
    if a.config:
        cap = json.load(open(a.config, encoding="utf-8")).get("heap", {}).get("max_object_mass", 0.0)
    if cap > 0:
        mass = {n: min(m, cap) for n, m in mass.items()}
    # a heap is its seed and size (and the configuration: one --work folder per configuration)
    sizes = {}
    for t in trials:
        if sizes.setdefault(t["heap_seed"], t["num_objects"]) != t["num_objects"]:
            sys.exit(f"{a.run}: heap seed {t['heap_seed']} appears with two sizes")
    seeds = sorted(sizes)
    os.makedirs(a.work, exist_ok=True)
    # the heaps, in parallel processes; each kept for the next call
    with concurrent.futures.ThreadPoolExecutor(max(1, a.jobs)) as pool:
        found = pool.map(
            lambda s: heap_objects(a.mechsearch, sizes[s], s, a.work, a.config, a.objects), seeds)
        names = dict(zip(seeds, found))
    classes, split = diagnose(trials, names, mass, a.vacuum_force / GRAVITY, a.payload)
    kinds = ["heavier than the vacuum holds", "heavier than the payload", "within the payload",
             "the target", "no failed action"]
    policies = sorted({t["policy"] for t in trials}, key=[t["policy"] for t in trials].index)
    result = {"run": a.run, "payload_kg": a.payload, "vacuum_force_n": a.vacuum_force,
              "heaps": len(seeds),
              "heaps_with_an_object_over_the_payload":
                  sum(max(mass[n] for n in names[s]) > a.payload for s in seeds),
              "step_limit_by_most_failed_object": {p: dict(classes[p]) for p in policies},
              "by_heaviest_object": {
                  p: {w: {"success": rate(c[1], c[0]), "step_limit": rate(c[2], c[0])}
                      for w, c in split[p].items()} for p in policies}}
    lines = [f"{len(seeds)} heaps; {result['heaps_with_an_object_over_the_payload']} hold an object "
             f"over {a.payload:g} kg.", "",
             "Step-limit trials by the object failed on most often:", "",
             "| policy | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for p in policies:
        lines.append(f"| {p} | " + " | ".join(str(classes[p][k]) for k in kinds) + " |")
    lines += ["", f"Success and step limit, by whether the heap holds an object over {a.payload:g} kg:",
              "", "| policy | heaps without: success | step limit | heaps with: success | step limit |",
              "|---|---|---|---|---|"]
    for p in policies:
        cells = []
        for w in ("without", "with"):
            c = result["by_heaviest_object"][p].get(w)
            cells += [pct(c["success"]), pct(c["step_limit"])] if c else ["-", "-"]
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    if a.md:
        open(a.md, "w", encoding="utf-8").write(text)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
