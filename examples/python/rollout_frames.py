"""A short rollout of a C++ policy that saves each step's frames: RGB, depth and labels.

    PYTHONPATH=build/python python3 examples/python/rollout_frames.py --out frames
"""

import argparse
import os

import numpy as np

import mechsearch


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=10)
    parser.add_argument("--policy", default="largest-first-push")
    parser.add_argument("--heap", type=int, default=0)
    parser.add_argument("--out", default="frames")
    parser.add_argument("--objects", default=None, help="object set folder (default: built-in)")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    env = mechsearch.SearchEnv(num_objects=args.num_objects, objects=args.objects)
    obs, info = env.reset(options={"heap_index": args.heap, "policy": args.policy})
    step = 0
    while obs is not None:
        # one picture per step: colour, depth and labels side by side
        row = np.concatenate([obs["rgb"], mechsearch.colorize_depth(obs["depth"]),
                              mechsearch.colorize_labels(obs["labels"])], axis=1)
        path = os.path.join(args.out, f"step_{step:02d}.png")
        mechsearch.write_png(path, row)
        action = env.policy_action(args.policy)
        obs, reward, terminated, truncated, info = env.step(action)
        outcome = info["action"]["success"] if info["action"] else None
        print(f"{path}: {action['primitive']} on label {action.get('label')} -> {outcome}")
        step += 1
        if terminated or truncated:
            break
    mechsearch.write_png(os.path.join(args.out, f"step_{step:02d}.png"), env.render())
    print(f"{info['end']} after {info['trial']['num_actions']} actions; frames in {args.out}")


if __name__ == "__main__":
    main()
