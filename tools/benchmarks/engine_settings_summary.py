#!/usr/bin/env python3
"""The figures of tools/benchmarks/engine_settings.sh, one row per setting.

Reads OUT/SETTING/ (profile_nN.json, heap_stats.json, grasps.json, budget_MODE.json, the
study folders), prints a table and writes OUT/summary.json. Grasp and trial success rates
carry their Wilson 95% interval.

    tools/benchmarks/engine_settings_summary.py OUT
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "study"))
from trial_lines import trial_lines  # noqa: E402

ORDER = ("defaults", "nativeccd_off", "islands_off", "sleep_on", "multiccd_off")


def wilson(k, n, z=1.96):
    if n == 0:
        return None, None
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return c - h, c + h


def load(path):
    with open(path) as f:
        return json.load(f)


def step_ms(profile):
    for p in profile["phases"]:
        if p["phase"] == "rollout: mj_step (all)":
            return p["median_ms"]
    return None


def setting_figures(d):
    f = {}
    for n in (10, 15, 20):
        f[f"ms_per_step_n{n}"] = step_ms(load(os.path.join(d, f"profile_n{n}.json")))
    s = load(os.path.join(d, "heap_stats.json"))["sizes"][0]
    f["target_visible_median"] = s["target_visible_fraction"]["median"]
    f["target_hidden_share"] = s["target_hidden_share"]
    f["on_object_per_heap_median"] = s["on_object_per_heap"]["median"]
    f["drift_median_m"] = s["drift"]["median_m"]
    f["heap_s_median"] = s["seconds_per_heap"]["median"]
    g = load(os.path.join(d, "grasps.json"))
    for p in g["primitives"]:
        if p["primitive"] in ("suction", "jaw"):
            k, n = p["succeeded"], p["planned"]
            f[f"{p['primitive']}_held"] = [k, n, k / n if n else None, *wilson(k, n)]
            f[f"{p['primitive']}_auc"] = p["roc_auc"]
    for mode in ("seed", "physical"):
        rows = load(os.path.join(d, f"budget_{mode}.json"))["rows"]
        f[f"{mode}_worker_s_per_trial"] = next(r for r in rows if r["num_objects"] == "all")[
            "worker_s_per_trial"]
        ok = [t["success"] for _, _, t in trial_lines(os.path.join(d, mode))]
        f[f"{mode}_success"] = [sum(ok), len(ok), *wilson(sum(ok), len(ok))]
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("out")
    a = ap.parse_args()
    names = [n for n in ORDER if os.path.isdir(os.path.join(a.out, n))]
    if not names:
        sys.exit(f"{a.out}: no setting folders")
    table = {n: setting_figures(os.path.join(a.out, n)) for n in names}
    print(f"{'setting':<14} {'ms/step 10/15/20':>18} {'vis':>5} {'hid':>5} {'on':>4} "
          f"{'drift':>6} {'heap s':>6} {'suction held':>18} {'jaw held':>16} "
          f"{'seed ws':>7} {'phys ws':>7}")
    for n in names:
        f = table[n]
        ms = "/".join(f"{f[f'ms_per_step_n{k}']:.3f}" for k in (10, 15, 20))
        held = lambda h: f"{h[0]}/{h[1]} {100 * h[2]:.0f}%" if h and h[1] else "-"  # noqa: E731
        print(f"{n:<14} {ms:>18} {f['target_visible_median']:5.2f} "
              f"{f['target_hidden_share']:5.2f} {f['on_object_per_heap_median']:4.0f} "
              f"{f['drift_median_m']:6.3f} {f['heap_s_median']:6.3f} "
              f"{held(f.get('suction_held')):>18} {held(f.get('jaw_held')):>16} "
              f"{f['seed_worker_s_per_trial']:7.3f} {f['physical_worker_s_per_trial']:7.3f}")
    tmp = os.path.join(a.out, "summary.json.partial")
    with open(tmp, "w") as fh:
        json.dump({"settings": table}, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, os.path.join(a.out, "summary.json"))


if __name__ == "__main__":
    main()
