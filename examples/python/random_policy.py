"""A random policy: a random primitive on a random visible object, each planned by C++.

    PYTHONPATH=build/python python3 examples/python/random_policy.py --episodes 2
"""

import argparse

import numpy as np

import mechsearch


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-objects", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--objects", default=None, help="object set folder (default: built-in)")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    env = mechsearch.SearchEnv(num_objects=args.num_objects, objects=args.objects, rgb=False)
    obs, info = env.reset(seed=args.seed)
    for episode in range(args.episodes):
        reward_sum = 0.0
        while obs is not None:
            labels = [int(l) for l in np.unique(obs["labels"]) if l > 0]
            # a random primitive on a random object; an infeasible one is drawn again
            for _ in range(20):
                action = env.plan(str(rng.choice(["suction", "jaw", "push"])),
                                  int(rng.choice(labels)))
                if action["valid"]:
                    break
            else:
                action = {"primitive": "stop", "reason": "nothing feasible drawn"}
            obs, reward, terminated, truncated, info = env.step(action)
            reward_sum += reward
            if terminated or truncated:
                break
        print(f"episode {episode}: {info['end']} after {info['trial']['num_actions']} actions, "
              f"reward {reward_sum}")
        obs, info = env.reset()


if __name__ == "__main__":
    main()
