"""Teacher labels: a navigator riding along with each robot, its action appended to the privileged state."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_plume  # noqa: F401  (registers the env)
from sb3_plume.envs import PlumeTrackingVecEnv
from sb3_plume.envs.task import PRIVILEGED_STATE_NAMES
from sb3_plume.experiments.policies import NavigatorPolicy, build_navigator

th.set_num_threads(1)
TEACHER = {"method": "surge-cast", "kwargs": {"wall_margin": 6, "lost_time": 3, "max_casts": 8}}
ENV_KWARGS = dict(observe_position=True, random_source=True, max_episode_seconds=120)


def test_the_label_is_the_action_of_the_navigator_following_the_executed_trajectory():
    env = gym.make("sb3_plume/PlumeTracking-v0", teacher=TEACHER, **ENV_KWARGS)
    obs, info = env.reset(seed=3)
    alongside = NavigatorPolicy(build_navigator("surge-cast", **TEACHER["kwargs"]))
    alongside.reset(obs, info)
    rng = np.random.default_rng(0)
    steps, labels = 0, set()
    done = False
    while not done:
        assert info["privileged_state"].shape == (len(PRIVILEGED_STATE_NAMES) + 1,)
        label = float(info["privileged_state"][-1])
        assert label == pytest.approx(float(alongside.act(obs, info)[0]), abs=1e-6)
        labels.add(round(label, 3))
        # Random actions: the navigator labels states it did not choose, as DAgger's teacher does.
        obs, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
        done = terminated or truncated
        steps += 1
    assert steps > 5 and len(labels) > 2


def test_the_batched_env_labels_each_robot_as_the_single_env_does():
    venv = PlumeTrackingVecEnv(2, teacher=TEACHER, **ENV_KWARGS)
    venv.seed(7)
    venv.reset()
    env = gym.make("sb3_plume/PlumeTracking-v0", teacher=TEACHER, **ENV_KWARGS)
    _, info = env.reset(seed=8)  # robot 1 of the batch is seeded with seed + 1
    np.testing.assert_allclose(venv.reset_infos[1]["privileged_state"], info["privileged_state"], atol=1e-6)
    rng = np.random.default_rng(1)
    for _ in range(20):
        actions = rng.uniform(-1, 1, (2, 1)).astype(np.float32)
        _, _, dones, infos = venv.step(actions)
        _, _, terminated, truncated, info = env.step(actions[1])
        np.testing.assert_allclose(infos[1]["privileged_state"], info["privileged_state"], atol=1e-6)
        if dones[1]:
            break


@pytest.mark.parametrize(("teacher", "message"), [
    ({"method": "nope"}, "unknown navigator 'nope'"),
    ({"kwargs": {}}, "must be a mapping"),
    ({"method": "surge-cast", "kwargs": {"bogus": 1}}, "bogus"),
])
def test_a_bad_teacher_is_a_clear_error(teacher, message):
    with pytest.raises(ValueError, match=message):
        gym.make("sb3_plume/PlumeTracking-v0", teacher=teacher)
