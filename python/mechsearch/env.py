"""SearchEnv: one mechanical-search trial per episode, with the Gymnasium API.

An episode is a heap generated as the study generates it and a trial on it that ends by the
seed's rules (the target extracted, the target removed, no action, more than three pushes in
a row, 2N actions). The C++ side renders, plans and simulates; Python sees arrays.
"""

from __future__ import annotations

import os

import numpy as np

from . import _core, spaces

try:  # a subclass of gymnasium.Env when gymnasium is importable, else a plain class
    import gymnasium as _gym

    _Base = _gym.Env
except ImportError:
    _Base = object

PRIMITIVES = ("suction", "jaw", "push")

# the trial end that is the environment's time limit (truncated); every other end terminates
_TRUNCATING_ENDS = ("step_limit",)


class SearchEnv(_Base):
    """Mechanical search on one heap per episode.

    Arguments:
        num_objects: objects per heap (N, 1-60).
        objects: an ObjectSet, a set's folder, or None for the built-in set.
        perception: "oracle" (ground-truth masks and target, the seed's simulation) or "rgbd"
            (depth-only segmentation and RGB recognition of the target).
        simulator: "physical" (the simulated cup and fingers) or "seed" (the seed's
            full-state planners and wrench-space rollouts); None keeps the configuration's.
        config: a partial configuration (dict, or a JSON file's path) over the defaults of
            ``mechsearch config``.
        study_seed: the study whose heaps reset() walks through (see reset).
        rgb: include the RGB frame in observations (one more render per step).
        action_cost: reward shaping; each executed action costs this much (default 0: the
            reward is 1 for extracting the target, else 0).

    Observations (dict of NumPy arrays): ``depth`` float32 (H, W) metres, planar z, 0 = no
    return; ``labels`` uint16 (H, W) object ids (oracle: object index + 1; rgbd: segments);
    ``rgb`` uint8 (H, W, 3); ``target_label`` int (0: not seen); ``intrinsics`` float64 (3, 3);
    ``camera_pose`` float64 (4, 4) world-from-camera (OpenCV camera frame). Depth and labels
    are read-only views of the C++ images, valid for as long as you hold them. ``env.history``
    holds the trial's actions so far (primitive, label in its own step's view, world position,
    success): what a policy may remember.

    Actions (dict): ``{"primitive": "suction" | "jaw" | "push" (or 0-2), "label": L}`` lets the
    C++ planner choose the parameters; adding ``position`` (and ``direction``; for a jaw also
    ``approach``; for a push ``end`` or ``direction`` with ``length``) gives them yourself;
    ``{"primitive": "stop"}`` ends the trial as "no action". ``plan()``, ``select()`` and
    ``policy_action()`` return such dicts. A bad action (unknown label, NaN, unknown primitive,
    no feasible plan) raises ValueError and leaves the episode as it was.

    One SearchEnv is used from one thread at a time (it holds an EGL context, made on the
    thread that constructed it).

    ``info`` carries ``end`` and ``reason`` (the trial's termination, "" while running),
    ``action`` (the executed action's record as in trials.jsonl: outcome, what left the bin,
    the planner's quality, steps) and, once the episode is over, ``trial`` (the whole trial
    record, a line of trials.jsonl).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, num_objects: int = 15, objects=None, perception: str = "oracle",
                 simulator: str | None = None, config=None, study_seed: int = 0,
                 rgb: bool = True, action_cost: float = 0.0, render_mode: str | None = "rgb_array"):
        from . import _objects  # the package's object-set resolution

        if isinstance(config, (str, os.PathLike)):
            import json

            with open(config) as f:
                config = json.load(f)
        overrides = dict(config or {})
        trial = dict(overrides.get("trial", {}))
        if perception not in ("oracle", "rgbd"):
            raise ValueError(f"perception: {perception!r} (oracle, rgbd)")
        trial["perception"] = dict(trial.get("perception", {}), mode=perception)
        if simulator is not None:
            if simulator not in ("physical", "seed"):
                raise ValueError(f"simulator: {simulator!r} (physical, seed)")
            trial["simulator"] = simulator
        overrides["trial"] = trial
        self.config = _core.resolve_config(overrides)
        self.num_objects = int(num_objects)
        self.objects = _objects(objects)
        self.study_seed = int(study_seed)
        self.rgb = bool(rgb)
        self.action_cost = float(action_cost)
        self.render_mode = render_mode
        self._episode = _core.Episode(self.objects, self.config, self.num_objects)
        self._heap_index = -1
        self._policy_name = "python"
        self.history = []

        cam = self.config["heap"]["camera"]
        h, w = int(cam["height"]), int(cam["width"])
        obs = {
            "depth": spaces.box(0.0, np.inf, (h, w), np.float32),
            "labels": spaces.box(0, 65535, (h, w), np.uint16),
            "target_label": spaces.discrete(65536),
            "intrinsics": spaces.box(-np.inf, np.inf, (3, 3), np.float64),
            "camera_pose": spaces.box(-np.inf, np.inf, (4, 4), np.float64),
        }
        if self.rgb:
            obs["rgb"] = spaces.box(0, 255, (h, w, 3), np.uint8)
        self.observation_space = spaces.dict_space(obs)
        # the label form; parameters may be added to the dict (see the class doc)
        self.action_space = spaces.dict_space({
            "primitive": spaces.discrete(len(PRIMITIVES)),
            "label": spaces.discrete(65536),
        })

    # the Gymnasium API

    def reset(self, seed: int | None = None, options: dict | None = None):
        """Starts an episode on a new heap.

        The heaps are those of a study: ``reset(seed=s)`` starts at heap 0 of study seed s and
        each later ``reset()`` takes the next heap, so episode k is heap k of
        ``mechsearch study run --seed s --num-objects N``. Options: ``heap_index`` (that heap),
        ``heap_seed`` (any heap seed), ``policy`` (the name the trial's random streams are
        drawn from, as the study does for a policy of that name; default "python").

        If the heap's target already left the bin while the heap settled, the trial is over
        before it starts: the observation is None and ``info["end"]`` says so (the study files
        such a trial as "target_removed"); call reset() again."""
        if seed is not None:
            self.study_seed = int(seed)
            self._heap_index = -1
        options = dict(options or {})
        unknown = set(options) - {"heap_index", "heap_seed", "policy"}
        if unknown:
            raise ValueError(f"unknown reset options: {sorted(unknown)}")
        if "heap_index" in options:
            index = int(options["heap_index"])
            if index < 0:
                raise ValueError("heap_index must be >= 0")
            self._heap_index = index
        else:
            self._heap_index += 1
        self._policy_name = str(options.get("policy", "python"))
        hs = (int(options["heap_seed"]) if "heap_seed" in options else
              _core.heap_seed(self.study_seed, self.num_objects, self._heap_index))
        self._episode.reset(hs, _core.trial_seed(hs, self._policy_name))
        info = {"heap_seed": hs, "heap_index": self._heap_index, "heap": self._episode.heap,
                "end": "", "reason": ""}
        if self._episode.done:  # e.g. the target fell out while the heap settled
            info.update(self._end_info())
            return None, info
        return self._observation(), info

    def step(self, action):
        """Executes one action; returns (obs, reward, terminated, truncated, info)."""
        action = self._action_dict(action)
        result = self._episode.step(action)
        info = {"end": "", "reason": "", "action": result["action"]}
        reward = -self.action_cost if result["action"] is not None else 0.0
        if not result["done"]:
            return self._observation(), reward, False, False, info
        info.update(self._end_info())
        success = info["end"] == "success"
        reward += 1.0 if success else 0.0
        truncated = info["end"] in _TRUNCATING_ENDS
        return None, reward, not truncated, truncated, info

    def render(self):
        """The RGB frame of the current state (uint8 H x W x 3)."""
        return self._episode.render_rgb()

    def close(self):
        self._episode = None

    # the C++ planners and policies on the current observation

    def plan(self, primitive, label: int) -> dict:
        """The C++ planner's best `primitive` action on `label` (``valid`` False with a
        ``reason`` when there is none), drawn as the seed's rule would draw it now."""
        return self._episode.plan(_primitive(primitive), int(label))

    def select(self, priority, pushes: bool = False) -> dict:
        """The seed's rule over a priority list: the first grasp above its object's threshold,
        else (if pushes) the first valid push; ``{"primitive": "stop", ...}`` when none."""
        return self._episode.select([int(l) for l in priority], bool(pushes))

    def priority(self, policy: str) -> list:
        """A built-in C++ policy's order of the visible labels (draws from the trial's policy
        stream: call it once per action to reproduce that policy's trial)."""
        return self._episode.prioritize(policy)

    def policy_action(self, policy: str) -> dict:
        """What a built-in C++ policy does now: its order, then the seed's rule."""
        pushes = {p["name"]: p["pushes"] for p in _core.policies()}
        if policy not in pushes:
            raise ValueError(f"unknown policy {policy!r} (known: {', '.join(pushes)})")
        return self.select(self.priority(policy), pushes[policy])

    def thresholds(self) -> dict:
        """The seed's grasp thresholds: t_thresh (the target, and all objects without pushing)
        and t_high (other objects, for policies that push)."""
        s = self.config["trial"]["search"]
        return {"t_thresh": s["t_thresh"], "t_high": s["t_high"]}

    @property
    def trial(self) -> dict:
        """The trial so far, as a line of trials.jsonl."""
        return self._episode.record()

    @property
    def heap(self) -> dict:
        """The heap: its seed, target, and each object's name, label, pose and visibility."""
        return self._episode.heap

    def images(self, amodal: bool = False) -> dict:
        """Depth, modal ids, RGB (and the amodal masks) of the current state, ground truth."""
        return self._episode.render(True, bool(amodal))

    # internals

    def _observation(self) -> dict:
        obs = self._episode.observation()
        self.history = obs.pop("history")
        if not self.rgb:
            obs.pop("rgb", None)  # RGB-D perception rendered it; the space has none
        elif "rgb" not in obs:
            obs["rgb"] = self._episode.render_rgb()
        return obs

    def _end_info(self) -> dict:
        record = self._episode.record()
        record["policy"] = self._policy_name
        record["heap_index"] = self._heap_index
        return {"end": record["end"], "reason": record["reason"], "trial": record}

    def _action_dict(self, action) -> dict:
        if self._episode is None:
            raise RuntimeError("the environment is closed")
        if not self._episode.started:
            raise RuntimeError("call reset() first")
        if not isinstance(action, dict):
            raise ValueError(f"an action is a dict, got {type(action).__name__}")
        action = dict(action)
        if "primitive" not in action:
            raise ValueError("action: 'primitive' is required")
        if action["primitive"] != "stop":
            action["primitive"] = _primitive(action["primitive"])
        if "label" in action:
            label = action["label"]
            if isinstance(label, float) or not isinstance(label, (int, np.integer)):
                raise ValueError(f"label: expected an integer, got {label!r}")
            action["label"] = int(label)
        return action


def _primitive(p) -> str:
    if isinstance(p, (int, np.integer)) and not isinstance(p, bool):
        if not 0 <= int(p) < len(PRIMITIVES):
            raise ValueError(f"primitive {int(p)} is not 0-{len(PRIMITIVES) - 1}")
        return PRIMITIVES[int(p)]
    if p in ("parallel-jaw",):
        return "jaw"
    if p not in PRIMITIVES:
        raise ValueError(f"unknown primitive {p!r} ({', '.join(PRIMITIVES)}, or stop)")
    return p
