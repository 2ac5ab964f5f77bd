"""mechsearch: mechanical search in simulation, from Python.

The core is C++ (mechsearch._core); this package gives it Python signatures:

    import mechsearch
    env = mechsearch.SearchEnv(num_objects=15)
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.policy_action("largest-first"))

- ``SearchEnv``: the Gymnasium-style environment (works without gymnasium; registers itself
  as ``mechsearch/Search-v0`` when gymnasium is importable).
- ``ObjectSet``, ``generate_objects``, ``import_meshes``: object sets.
- ``generate_heap``, ``Renderer``: heaps and their images as arrays.
- ``plan``: the C++ planners on a given depth image and mask.
- ``policies``: the C++ policies (the seed's five, then mechsearch's own); ``bench``: a study
  over the same heaps as ``mechsearch study run``, with built-in or Python policies, writing
  the same trials.jsonl.
- ``heap_stats``, ``grasp_tables``, ``perception_eval``, ``physics_sweep``, ``scaling``: the
  measuring commands (``mechsearch heap-stats``, ``objects grasps``, ``eval perception``,
  ``physics-sweep``, ``scaling``) as functions returning the figures their --json writes.
- ``grasp_eval``, ``rollout``, ``profile``, ``dataset_generate``, ``dataset_verify``,
  ``dataset_merge`` and, where Bullet was found, ``peer``: the running commands (``eval
  grasps``, ``rollout``, ``profile``, ``dataset generate | verify | merge``, ``peer``), each
  returning what its --json (or rollout's trial.json) writes.
- ``statistics``: the reports' intervals and tests (Wilson, t, bootstrap, paired differences,
  McNemar); ``compare_studies``: two runs on their shared heaps, as ``mechsearch study
  compare``.
"""

from __future__ import annotations

import os
from typing import Callable, Iterable, Sequence, Union

from . import _core
from ._core import ObjectSet, Renderer, Heap, default_config, resolve_config, heap_seed, trial_seed
from ._core import read_trials, write_png, colorize_depth, colorize_labels, label_at, occluders_first_order
from ._core import compare_studies
from . import statistics
from .env import SearchEnv

__version__ = _core.__version__

__all__ = [
    "SearchEnv", "ObjectSet", "Renderer", "Heap", "generate_objects", "import_meshes",
    "generate_heap", "plan", "policies", "bench", "default_config", "resolve_config",
    "heap_seed", "trial_seed", "read_trials", "builtin_objects", "write_png", "colorize_depth",
    "colorize_labels", "label_at", "occluders_first_order", "statistics", "compare_studies",
    "heap_stats", "grasp_tables", "perception_eval", "physics_sweep", "scaling",
    "grasp_eval", "rollout", "profile", "dataset_generate", "dataset_verify", "dataset_merge",
] + (["peer"] if hasattr(_core, "peer") else [])

_builtin = None


def builtin_objects() -> ObjectSet:
    """The built-in object set (generated once into the user cache, then reused)."""
    global _builtin  # a cache of an immutable value, not state that changes results
    if _builtin is None:
        _builtin = ObjectSet.builtin()
    return _builtin


def _objects(objects) -> ObjectSet:
    if objects is None:
        return builtin_objects()
    if isinstance(objects, ObjectSet):
        return objects
    return ObjectSet(os.fspath(objects))


def heap_stats(objects=None, **options) -> dict:
    """``mechsearch heap-stats``: options sizes, heaps, seed, jobs, config (a dict)."""
    return _core.heap_stats(_objects(objects), **options)


def grasp_tables(objects=None, **options) -> dict:
    """``mechsearch objects grasps``: options seed, jobs."""
    return _core.grasp_tables(_objects(objects), **options)


def perception_eval(objects=None, **options) -> dict:
    """``mechsearch eval perception``: options sizes, heaps, seed, jobs, k, k_tilted, noise,
    noise_sweep, search_views, config (a dict)."""
    return _core.perception_eval(_objects(objects), **options)


def physics_sweep(objects=None, **options) -> dict:
    """``mechsearch physics-sweep``: options sizes, heaps, seed, only, config (a dict)."""
    return _core.physics_sweep(_objects(objects), **options)


def scaling(objects=None, **options) -> dict:
    """``mechsearch scaling``: options sizes, heaps, frames, seed, config (a dict)."""
    return _core.scaling(_objects(objects), **options)


def grasp_eval(objects=None, **options) -> dict:
    """``mechsearch eval grasps`` at one size: options num_objects, heaps, seed, primitives (a
    list of "suction", "jaw", "push"), objects_per_heap, jobs, config (a dict; its
    trial.simulator chooses the simulator)."""
    return _core.grasp_eval(_objects(objects), **options)


def rollout(objects, out, **options) -> dict:
    """``mechsearch rollout``: the study's trial of one policy on one heap, with its pictures
    and trial.json written into `out`; returns the trial record. Options policy, num_objects,
    heap, seed, video (an .avi path), video_every, config (a dict). `objects` may be None (the
    built-in set)."""
    return _core.rollout(_objects(objects), os.fspath(out), **options)


def profile(objects=None, **options) -> dict:
    """``mechsearch profile``: options num_objects, heaps, seed, policy, config (a dict)."""
    return _core.profile(_objects(objects), **options)


def dataset_generate(objects, out, **options) -> dict:
    """``mechsearch dataset generate`` into `out`: options heaps, views, min_objects,
    max_objects, seed, test_every, jobs, shard_index, shard_count, resume, config (a dict).
    `objects` may be None (the built-in set)."""
    return _core.dataset_generate(_objects(objects), os.fspath(out), **options)


def dataset_verify(dir, jobs: int = 1) -> dict:
    """``mechsearch dataset verify``: {"ok", "problems", "scenes", "images", "annotations"}."""
    return _core.dataset_verify(os.fspath(dir), int(jobs))


def dataset_merge(sources: Iterable, out) -> dict:
    """``mechsearch dataset merge``: the complete scenes of `sources` into `out`, the global
    files rebuilt when no scene is missing."""
    return _core.dataset_merge([os.fspath(s) for s in sources], os.fspath(out))


if hasattr(_core, "peer"):
    def peer(objects=None, **options) -> dict:
        """``mechsearch peer``: options num_objects, heaps, seed, config (a dict)."""
        return _core.peer(_objects(objects), **options)


def generate_objects(dir, count: int, seed: int = 0, workers: int = 0) -> ObjectSet:
    """Generates `count` procedural objects into `dir` (as ``mechsearch objects generate``)."""
    return _core.generate_objects(os.fspath(dir), int(count), int(seed), int(workers))


def import_meshes(files: Iterable, out, scale: float = 1.0, units: str = "m",
                  density: float = 500.0, max_hulls: int = 16, timeout_s: float = 60.0,
                  memory: str = "4G") -> list:
    """Imports mesh files into the object set folder `out`, each in its own process (a file
    that crashes or hangs fails alone). Returns one report dict per file (``ok``, ``error``)."""
    return _core.import_meshes([os.fspath(f) for f in files], os.fspath(out), float(scale),
                               units, float(density), int(max_hulls), float(timeout_s), memory)


def generate_heap(num_objects: int, seed: int, objects=None, config: dict | None = None,
                  renderer: Renderer | None = None) -> Heap:
    """Drops and settles one heap as the study does for that seed. ``heap.info`` describes it;
    ``heap.render(renderer)`` returns depth (float32 m), modal (uint16 ids), rgb and amodal."""
    return _core.generate_heap(_objects(objects), int(num_objects), int(seed), config,
                               renderer if renderer is not None else Renderer())


def plan(primitive, depth, mask, config: dict | None = None, seed: int = 0) -> dict:
    """The C++ planner of `primitive` ("suction", "jaw", "push") on a depth image (float32 m,
    the configured camera's size and pose) and an object's mask; returns its action dict
    (``valid``, ``quality``, ``position``, ``direction``, ...)."""
    return _core.plan(primitive, depth, mask, config, int(seed))


def policies() -> list:
    """The built-in C++ policies: dicts of name, title, whether it pushes and whether it is one
    of the seed's five."""
    return _core.policies()


PolicyLike = Union[str, Callable]


def _policy_entry(p, i: int):
    if isinstance(p, str):
        return p
    if not callable(p):
        raise ValueError(f"policy {i}: expected a built-in name or a callable, got {p!r}")
    name = getattr(p, "policy_name", None) or getattr(p, "__name__", None) or f"python-{i}"
    pushes = bool(getattr(p, "pushes", False))
    return (str(name), p, pushes)


def bench(policy: PolicyLike | Sequence[PolicyLike], out, num_objects=(10, 15, 20),
          heaps: int = 1000, seed: int = 0, jobs: int = 1, objects=None,
          config: dict | None = None, resume: bool = False, shard: tuple = (0, 1),
          progress: bool = True) -> dict:
    """Runs a study into the folder `out`, on the same heaps as ``mechsearch study run``
    with the same seed and sizes, writing the same run.json and trials.jsonl (read them back
    with ``read_trials`` or ``mechsearch study report``).

    A policy is a built-in name ("largest-first", ...) or a callable ``f(obs) -> labels``: it
    gets the observation dict (depth, labels, target_label, intrinsics, camera_pose,
    ``history``: the trial's actions so far, and ``seed``: a number drawn for this decision
    from the trial's stream, for deterministic randomness) and returns the visible labels in the order to try them; the seed's rule then
    acts on that order. Its name is ``f.policy_name`` or ``f.__name__``; ``f.pushes = True``
    makes it a "+ Pushing" policy. The run records names, not code: give a changed policy a
    new name or a new folder. With jobs > 1 the C++ work runs in parallel and the callables
    take turns (the GIL)."""
    items = [policy] if isinstance(policy, str) or callable(policy) else list(policy)
    entries = [_policy_entry(p, i) for i, p in enumerate(items)]
    sizes = [int(num_objects)] if isinstance(num_objects, int) else [int(n) for n in num_objects]
    try:
        return _core.bench(_objects(objects), entries, sizes, int(heaps), int(seed), int(jobs),
                           config, os.fspath(out), bool(resume), int(shard[0]), int(shard[1]),
                           bool(progress))
    except RuntimeError as e:
        # the study runner speaks the CLI's flags; say it in this function's words
        text = str(e).replace("pass --resume", "pass resume=True").replace("--out", "out")
        if text != str(e):
            raise RuntimeError(text) from None
        raise


# registered with gymnasium when it is importable (it is not a Debian package)
try:  # pragma: no cover - depends on the environment
    import gymnasium as _gymnasium

    if "mechsearch/Search-v0" not in _gymnasium.registry:
        _gymnasium.register(id="mechsearch/Search-v0", entry_point="mechsearch.env:SearchEnv")
except ImportError:
    pass
