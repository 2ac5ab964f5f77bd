"""SearchEnv: spaces and dtypes, determinism, bad actions, rewards, the trial record."""

import math

import numpy as np
import pytest

import mechsearch
from conftest import outcome


@pytest.fixture
def env(objects):
    return mechsearch.SearchEnv(num_objects=6, objects=objects)


def test_observations_have_the_declared_spaces_and_dtypes(env):
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    h, w = env.config["heap"]["camera"]["height"], env.config["heap"]["camera"]["width"]
    assert obs["depth"].dtype == np.float32 and obs["depth"].shape == (h, w)
    assert obs["labels"].dtype == np.uint16 and obs["labels"].shape == (h, w)
    assert obs["rgb"].dtype == np.uint8 and obs["rgb"].shape == (h, w, 3)
    assert obs["intrinsics"].shape == (3, 3) and obs["camera_pose"].shape == (4, 4)
    assert obs["intrinsics"][0, 0] == pytest.approx(env.config["heap"]["camera"]["fx"])
    # metres: the bin floor lies about the camera height away
    floor = np.median(obs["depth"][obs["labels"] == 0])
    assert 0.3 < floor < 2.0
    # oracle labels are object index + 1, and the target is one of them when visible
    assert set(np.unique(obs["labels"])) - {0} <= set(range(1, 7))
    assert obs["target_label"] == info["heap"]["target_label"] or obs["target_label"] == 0
    # the C++ pixels are shared, not to be written
    with pytest.raises(ValueError):
        obs["depth"][0, 0] = 1.0
    sample = env.action_space.sample()
    assert set(sample) == {"primitive", "label"}
    assert env.render().shape == (h, w, 3)


def test_the_same_seed_gives_the_same_observations_and_outcomes(objects):
    a = mechsearch.SearchEnv(num_objects=6, objects=objects, rgb=False)
    b = mechsearch.SearchEnv(num_objects=6, objects=objects, rgb=False)
    oa, _ = a.reset(seed=3)
    ob, _ = b.reset(seed=3)
    assert np.array_equal(oa["depth"], ob["depth"])
    assert np.array_equal(oa["labels"], ob["labels"])
    ra = a.step(a.policy_action("preempted-random"))
    rb = b.step(b.policy_action("preempted-random"))
    drop = ("execute_ms", "render_ms", "plan_ms", "perceive_ms", "phase_ms")
    assert {k: v for k, v in ra[4]["action"].items() if k not in drop} == \
        {k: v for k, v in rb[4]["action"].items() if k not in drop}
    # another heap differs; reset() walks the study's heaps in order
    oc, info = a.reset()
    assert info["heap_index"] == 1
    assert not np.array_equal(oc["depth"], oa["depth"])
    assert info["heap_seed"] == mechsearch.heap_seed(3, 6, 1)


def test_bad_actions_raise_value_error_and_leave_the_episode_usable(env):
    obs, _ = env.reset(seed=1)
    # an object with a valid suction plan: the target when it has one, else the first that does
    labels = [int(obs["target_label"])] if obs["target_label"] else []
    labels += [int(l) for l in np.unique(obs["labels"]) if l > 0]
    label = next(l for l in labels if env.plan("suction", l)["valid"])
    depth_before = obs["depth"].copy()
    good = env.plan("suction", label)
    bad = [
        {"primitive": "suction", "label": 999},                      # not in the view
        {"primitive": "suction", "label": 0},                        # background
        {"primitive": "grab", "label": label},                       # no such primitive
        {"primitive": 7, "label": label},
        {"primitive": "suction", "label": 1.5},                      # not an integer
        {"primitive": "suction", "label": label,
         "position": [math.nan, 0.0, 0.05], "direction": [0, 0, -1]},  # NaN
        {"primitive": "suction", "label": label,
         "position": [0.0, 0.0, 0.05], "direction": [0, 0, 0]},       # no direction
        {"primitive": "push", "label": label, "position": [0, 0, 0.01]},  # no end
        {"label": label},                                            # no primitive
        "suction",                                                   # not a dict
        {"primitive": "suction", "label": label, "position": [0.0, 0.0, 0.05],
         "direction": [0, 0, -1], "quality": "high"},                # a value of the wrong type
        dict(good, valid=False, reason="made invalid"),              # a plan that is none
    ]
    for action in bad:
        with pytest.raises(ValueError):
            env.step(action)
        assert env.trial["num_actions"] == 0, action
    # the same view, and a good action still runs
    assert np.array_equal(env._observation()["depth"], depth_before)
    obs, reward, terminated, truncated, info = env.step(good)
    assert env.trial["num_actions"] == 1
    assert info["action"]["primitive"] == "suction"
    assert info["action"]["quality"] == pytest.approx(good["quality"])


def test_parameters_given_by_hand_are_executed(env):
    obs, _ = env.reset(seed=2)
    label = int(np.unique(obs["labels"])[-1])
    # a suction on bare floor far from everything: executed, and fails
    action = {"primitive": "suction", "label": label, "position": [0.18, -0.12, 0.0],
              "direction": [0.0, 0.0, -1.0], "quality": 0.5}
    obs, reward, terminated, truncated, info = env.step(action)
    assert info["action"]["success"] is False
    assert info["action"]["quality"] == 0.5
    assert reward == 0.0 and not terminated


def test_rewards_and_ends_follow_the_trial(objects):
    env = mechsearch.SearchEnv(num_objects=6, objects=objects, rgb=False, action_cost=0.1)
    obs, _ = env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(env.policy_action("largest-first"))
        total += reward
        steps += 1
        if terminated or truncated:
            break
    trial = info["trial"]
    assert trial["num_actions"] == steps
    assert total == pytest.approx((1.0 if trial["success"] else 0.0) - 0.1 * steps)
    assert truncated == (trial["end"] == "step_limit")
    assert info["end"] == trial["end"]
    with pytest.raises(RuntimeError):
        env.step({"primitive": "suction", "label": 1})


def test_stop_ends_the_episode_as_no_action(env):
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step({"primitive": "stop"})
    assert obs is None and terminated and not truncated and reward == 0.0
    assert info["end"] == "no_action" and info["trial"]["num_actions"] == 0


def test_the_trial_record_has_the_fields_of_a_study_line(objects, tmp_path):
    mechsearch.bench("largest-first", tmp_path / "run", num_objects=6, heaps=1,
                     objects=objects, progress=False)
    line = mechsearch.read_trials(str(tmp_path / "run" / "trials.jsonl"))[0]
    env = mechsearch.SearchEnv(num_objects=6, objects=objects, rgb=False)
    env.reset(seed=0)
    env.step({"primitive": "stop"})
    assert set(env.trial) == set(line)


def test_label_at_finds_the_label_a_world_point_falls_on(env):
    obs, _ = env.reset(seed=0)
    k, pose = obs["intrinsics"], obs["camera_pose"]
    for v, u in [(200, 260), (150, 300), (10, 10)]:
        z = float(obs["depth"][v, u])
        camera = np.array([(u - k[0, 2]) * z / k[0, 0], (v - k[1, 2]) * z / k[1, 1], z])
        world = pose[:3, :3] @ camera + pose[:3, 3]
        assert mechsearch.label_at(obs["labels"], k, pose, world) == obs["labels"][v, u]
    behind = pose[:3, 3] + 0.5 * pose[:3, 2] * -1.0  # behind the camera
    assert mechsearch.label_at(obs["labels"], k, pose, behind) == 0
