"""Shared fixtures: a small procedural object set, and a check that MuJoCo never warned."""

import os
import sys

import pytest

import mechsearch
from mechsearch import _core

EXAMPLES = os.environ.get("MECHSEARCH_EXAMPLES",
                          os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python"))
sys.path.insert(0, os.path.abspath(EXAMPLES))


@pytest.fixture(scope="session")
def objects(tmp_path_factory):
    """40 procedural objects: small heaps of them generate in a fraction of a second."""
    return mechsearch.generate_objects(tmp_path_factory.mktemp("objects"), 40, seed=0)


@pytest.fixture(autouse=True)
def no_mujoco_warnings():
    _core.mujoco_warnings()
    yield
    warnings = _core.mujoco_warnings()
    assert not warnings, f"MuJoCo warned: {warnings}"


def outcome(trial):
    """A trial record without its wall-clock figures: equal for two runs of the same trial."""
    t = {k: v for k, v in trial.items() if k not in ("wall_s", "heap_s")}
    t["actions"] = [{k: v for k, v in a.items()
                     if k not in ("plan_ms", "render_ms", "execute_ms", "perceive_ms", "phase_ms")}
                    for a in trial["actions"]]
    return t
