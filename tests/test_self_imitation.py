"""Self-imitation: which run is kept, and that best-of-K selection improves on a teacher that cannot reach the goal."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from sb3_plume.experiments.dagger import RelabelledEpisode, rollout_relabelled
from sb3_plume.experiments.self_imitation import SelfImitationSettings, select_episode, self_imitation
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


class ReachEnv(gym.Env[np.ndarray, np.ndarray]):
    """Walk from x = 0 to x >= ``goal`` within ``horizon`` steps, moving 0.25 a per step (4 steps at a = +1).

    obs = [x / goal, t / horizon]; the episode ends at the goal (success) or after ``horizon`` steps.
    """

    def __init__(self, goal: float = 1.0, horizon: int = 10):
        self.goal, self.horizon = goal, horizon
        self.observation_space = spaces.Box(-5.0, 5.0, shape=(2,), dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)

    def _obs(self):
        return np.array([self.x / self.goal, self.t / self.horizon], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.x, self.t = 0.0, 0
        return self._obs(), {}

    def step(self, action):
        self.x += 0.25 * float(np.asarray(action).reshape(-1)[0])
        self.t += 1
        success = self.x >= self.goal
        done = success or self.t >= self.horizon
        return self._obs(), float(success), done, False, {"is_success": success}


class StandStill:
    """A teacher that never moves: DAgger from it can only teach standing still."""

    def reset(self, obs, info):
        pass

    def act(self, obs, info):
        return np.zeros(1, dtype=np.float32)


def episode(steps: int, success: bool, fill: float) -> RelabelledEpisode:
    return RelabelledEpisode(np.zeros((steps + 1, 2), np.float32), np.full((steps, 1), fill, np.float32),
                             np.full((steps, 1), -9.0, np.float32), success)


def test_select_keeps_the_fastest_better_noisy_run_with_its_own_actions_else_the_teachers_labels():
    chosen, noisy = select_episode(episode(20, False, 0.0), [episode(15, True, 0.5), episode(12, True, 0.7),
                                                             episode(8, False, 0.9)], min_gain=5)
    assert noisy and len(chosen.actions) == 12
    np.testing.assert_array_equal(chosen.labels, chosen.actions)  # labelled with what it did
    # A successful deterministic run is replaced only by one at least min_gain steps shorter.
    chosen, noisy = select_episode(episode(14, True, 0.0), [episode(10, True, 0.5)], min_gain=5)
    assert not noisy and len(chosen.actions) == 14 and (chosen.labels == -9.0).all()  # teacher's labels
    chosen, noisy = select_episode(episode(15, True, 0.0), [episode(10, True, 0.5)], min_gain=5)
    assert noisy and len(chosen.actions) == 10
    chosen, noisy = select_episode(episode(15, False, 0.0), [episode(10, False, 0.5)], min_gain=5)
    assert not noisy


def test_self_imitation_goes_beyond_a_teacher_that_never_reaches_the_goal():
    model = RecurrentTD3("MlpLstmPolicy", make_vec_env(ReachEnv, n_envs=1, seed=0), learning_rate=3e-3, seed=0,
                         policy_kwargs=dict(features_dim=16, rnn_hidden_size=16, net_arch=[16]))
    rng = np.random.default_rng(0)

    def success_rate() -> float:
        runs = rollout_relabelled(model, StandStill(), ReachEnv(), list(range(100, 120)), 0.0, rng)
        return float(np.mean([r.success for r in runs]))

    assert success_rate() == 0.0  # the fresh actor's outputs are near zero: 10 steps reach nowhere near 1
    settings = SelfImitationSettings(rounds=3, episodes=20, candidates=8, noise_std=0.8, min_gain=1,
                                     gradient_steps=150, batch_size=16)
    log = []
    self_imitation(model, StandStill(), ReachEnv, settings, seed=0, log=log.append)
    assert log[0]["improved"] > 0.1  # noise found the goal on some seeds
    assert success_rate() == 1.0      # and the student now walks there without noise; its teacher never does


def test_bad_settings_name_the_accepted_range():
    with pytest.raises(ValueError, match="self-imitation candidates"):
        SelfImitationSettings(candidates=0).validate()
    with pytest.raises(ValueError, match=r"noise_std=0.0 must be in \(0, 2\]"):
        SelfImitationSettings(noise_std=0.0).validate()
    with pytest.raises(ValueError, match=r"action_noise_std=-1 must be in \[0, 2\]"):
        rollout_relabelled(None, StandStill(), ReachEnv(), [0], 0.0, np.random.default_rng(0), action_noise_std=-1)
