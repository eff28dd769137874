"""Teacher labels: a navigator riding along with each robot, its action appended to the privileged state, and the
RL anchor that pulls the actor towards it."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from privileged_cue_recall import PrivilegedCueRecallEnv

import sb3_plume  # noqa: F401  (registers the env)
from sb3_plume.envs import PlumeTrackingVecEnv
from sb3_plume.envs.task import PRIVILEGED_STATE_NAMES
from sb3_plume.experiments.policies import NavigatorPolicy, build_navigator
from sb3_plume.recurrent_td3 import RecurrentTD3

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


class OppositeTeacherCueRecall(PrivilegedCueRecallEnv):
    """CueRecall whose privileged state is a teacher's label: the opposite of the cue, against the reward."""

    def _state(self) -> dict[str, Any]:
        return {"privileged_state": np.array([-self._cue], dtype=np.float32)}


def agreement_with_the_teacher(anchor_weight: float) -> float:
    """Mean of action x label over fresh episodes after training with the teacher anchor."""
    env = OppositeTeacherCueRecall()
    model = RecurrentTD3("MlpLstmPolicy", env, batch_size=8, learning_starts=30, seed=0, policy_delay=1,
                         learning_rate=3e-3, anchor_weight=anchor_weight, anchor_to="teacher",
                         policy_kwargs=dict(net_arch=[16], features_dim=16, rnn_hidden_size=16,
                                            privileged_state_dim=1))
    model.learn(600)
    products = []
    for seed in range(20):
        obs, info = env.reset(seed=100 + seed)
        state, start, done = None, np.array([True]), False
        while not done:
            action, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
            products.append(float(action[0]) * float(info["privileged_state"][0]))
            obs, _, terminated, truncated, info = env.step(action)
            start, done = np.array([False]), terminated or truncated
    return float(np.mean(products))


def test_the_teacher_anchor_pulls_the_actor_towards_the_labels_against_the_reward():
    anchored, plain = agreement_with_the_teacher(1000.0), agreement_with_the_teacher(0.0)
    assert anchored > 0.5  # 1 = the teacher's action at every step
    assert anchored > plain + 0.2


def test_a_teacher_anchor_needs_the_labels_in_the_privileged_state():
    model = RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10, anchor_weight=1.0, anchor_to="teacher",
                         policy_kwargs=dict(net_arch=[8], features_dim=8, rnn_hidden_size=8))
    with pytest.raises(ValueError, match=r"anchor_to='teacher' reads the teacher's action \(1 values\).*"
                                         r"privileged_state_dim=0"):
        model.learn(20)
    with pytest.raises(ValueError, match="anchor_to='nope' must be one of policy, teacher"):
        RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), anchor_to="nope")
