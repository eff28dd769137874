"""A plume whose wind scheme diverges ends that robot's training episode, not the run (``end_diverged_episodes``).

The divergence is provoked as the simulator's real stability check sees it: a NaN put in one plume's wind field.
"""

from __future__ import annotations

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv
from sb3_plume.experiments.training import make_training_env
from sb3_plume.simulator import PlumeConfig, PlumeInstabilityError, PlumeSimulator

ENV = {"zeta": 2.0, "start": (80.0, -40.0), "max_episode_seconds": 400.0}


def test_unstable_names_the_diverged_plume_and_the_others_advance_untouched():
    config = PlumeConfig(zeta=2.0)
    sim, reference = PlumeSimulator(config, n_envs=2), PlumeSimulator(config, n_envs=2)
    for s in (sim, reference):
        s.reset([np.random.default_rng(0), np.random.default_rng(1)])
    sim.u[1, 10, 10] = np.nan
    with pytest.raises(PlumeInstabilityError, match="environment 1"):
        sim.advance(1.0)
    reference.advance(1.0)
    assert sim.unstable().tolist() == [False, True]
    assert sim.unstable([0]).tolist() == [False]
    np.testing.assert_array_equal(sim.time, reference.time)
    np.testing.assert_array_equal(sim.u[0], reference.u[0])
    np.testing.assert_array_equal(sim.fx[0, : sim.count[0]], reference.fx[0, : reference.count[0]])


def test_batched_env_truncates_only_the_diverged_episode_with_a_finite_observation():
    env = PlumeTrackingVecEnv(3, episodes={"end_diverged_episodes": True}, **ENV)
    env.seed(0)
    env.reset()
    env.task.sim.u[1, 10, 10] = np.nan
    obs, reward, dones, infos = env.step(np.zeros(3))
    assert dones.tolist() == [False, True, False]
    assert infos[1]["plume_diverged"] and infos[1]["TimeLimit.truncated"]
    assert not infos[0]["plume_diverged"] and not infos[2]["plume_diverged"]
    assert np.isfinite(infos[1]["terminal_observation"]).all() and np.isfinite(obs).all()
    assert np.isfinite(reward).all()
    for _ in range(5):  # the robot's next episode runs in a fresh plume
        obs, _, dones, infos = env.step(np.zeros(3))
        assert np.isfinite(obs).all() and not any(info["plume_diverged"] for info in infos)


def test_without_the_option_the_divergence_raises():
    env = PlumeTrackingVecEnv(2, **ENV)
    env.seed(0)
    env.reset()
    env.task.sim.u[0, 10, 10] = np.nan
    with pytest.raises(PlumeInstabilityError):
        env.step(np.zeros(2))


def test_a_reset_whose_plume_diverges_draws_the_next_episode(monkeypatch):
    env = PlumeTrackingEnv(episodes={"end_diverged_episodes": True}, **ENV)
    sim = env.task.sim
    real_reset, calls = type(sim).reset, []

    def reset_diverging_once(rngs, env_ids=None):
        real_reset(sim, rngs, env_ids)
        calls.append(1)
        if len(calls) == 1:
            sim.u[0, 10, 10] = np.nan
            sim.advance(1.0, [0])

    monkeypatch.setattr(sim, "reset", reset_diverging_once)
    obs, info = env.reset(seed=3)
    assert len(calls) == 2 and info["diverged_skipped"] == 1 and not info["plume_diverged"]
    assert np.isfinite(obs).all()
    obs, _, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
    assert np.isfinite(obs).all() and not info["plume_diverged"]


def test_the_training_env_ends_diverged_episodes():
    for n_envs in (1, 2):
        env = make_training_env(2.0, seed=0, env_kwargs={"max_episode_seconds": 400.0}, n_envs=n_envs)
        inner = env.venv if n_envs > 1 else env.envs[0].unwrapped
        assert inner.task_config.episodes.end_diverged_episodes
