#!/usr/bin/env python3
"""ms per MuJoCo step on saved heaps, one engine setting at a time, alternating on the same heaps.

Each heap (an MJCF file from `mechsearch heap --save-mjcf`) is stepped STEPS times after the same
small random shove, once per setting and round, the settings in turn (default, then each
change), so every setting sees the same heaps at the same moments of a noisy machine. Prints the
median ms per step per heap size and setting, and writes them with every sample to --json.
Uses the `mujoco` Python package of .venv/ (the engine the C++ core links).

    .venv/bin/python tools/benchmarks/engine_step_bench.py HEAP.xml... [--steps 1500]
        [--rounds 3] [--json OUT]
"""
import argparse
import json
import os
import re
import statistics
import time

import mujoco
import numpy as np

SETTINGS = {
    "defaults": (0, 0),
    "islands off": (mujoco.mjtDisableBit.mjDSBL_ISLAND, 0),
    "native CCD off": (mujoco.mjtDisableBit.mjDSBL_NATIVECCD, 0),
    "multiccd off": (mujoco.mjtDisableBit.mjDSBL_MULTICCD, 0),
    "sleeping on": (0, mujoco.mjtEnableBit.mjENBL_SLEEP),
}


def run(model, disable, enable, steps, seed):
    model.opt.disableflags = base_disable | int(disable)
    model.opt.enableflags = base_enable | int(enable)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    # the same shove for every setting: a small random velocity on every free body
    rng = np.random.default_rng(seed)
    data.qvel[:] = rng.normal(0.0, 0.05, model.nv)
    start = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(model, data)
    return 1e3 * (time.perf_counter() - start) / steps, data.ncon


def main():
    global base_disable, base_enable
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("heaps", nargs="+")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json")
    a = ap.parse_args()
    samples = {}
    for path in a.heaps:
        model = mujoco.MjModel.from_xml_path(path)
        base_disable, base_enable = model.opt.disableflags, model.opt.enableflags
        n = len(re.findall(r'<body name="obj_\d+"', open(path).read()))
        for r in range(a.rounds):
            for name, (disable, enable) in SETTINGS.items():
                ms, ncon = run(model, disable, enable, a.steps, seed=r)
                samples.setdefault((n, name), []).append(ms)
    rows = []
    print(f"mujoco {mujoco.__version__}, {a.steps} steps a run, {a.rounds} rounds")
    print(f"{'N':>3} {'setting':<16} {'ms/step':>8} {'/ defaults':>10} {'runs':>5}")
    for n in sorted({k[0] for k in samples}):
        base = statistics.median(samples[(n, "defaults")])
        for name in SETTINGS:
            med = statistics.median(samples[(n, name)])
            rows.append({"num_objects": n, "setting": name, "ms_per_step": med,
                         "over_defaults": med / base, "samples": samples[(n, name)]})
            print(f"{n:>3} {name:<16} {med:8.3f} {med / base:10.2f} {len(samples[(n, name)]):>5}")
    if a.json:
        tmp = a.json + ".partial"
        with open(tmp, "w") as f:
            json.dump({"mujoco": mujoco.__version__, "steps": a.steps, "rounds": a.rounds,
                       "heaps": [os.path.basename(h) for h in a.heaps], "rows": rows}, f, indent=1)
            f.write("\n")
        os.replace(tmp, a.json)


if __name__ == "__main__":
    main()
