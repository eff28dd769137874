"""Potential-based distance shaping (Ng, Harada & Russell 1999), a dense training reward.

Every step adds gamma * Phi(after) - Phi(before) with Phi = -k * (distance to the source, m,
``info["distance_to_source"]``) and Phi = 0 after a terminal step (a truncated episode bootstraps from Phi(after)).
Over an episode the added rewards telescope to k * (start distance), the same for every policy, so with ``gamma``
equal to the agent's discount the best policy is unchanged, while moving toward the source pays off at once.
Training only: it reads the source, which the observation never holds.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn, VecEnvWrapper

from sb3_plume.envs.wrappers.base import column, plume_env


def shaped_rewards(rewards: np.ndarray, distance_before: np.ndarray, distance_after: np.ndarray,
                   terminated: np.ndarray, k: float, gamma: float) -> np.ndarray:
    """``rewards`` + gamma * Phi(after) - Phi(before), Phi = -k d (d in m) and Phi = 0 after a terminal step."""
    potential_after = np.where(terminated, 0.0, -k * distance_after)
    return rewards + gamma * potential_after + k * distance_before


def check_shaping(k: float, gamma: float) -> tuple[float, float]:
    if not (math.isfinite(k) and 0.0 <= k <= 1e3):
        raise ValueError(f"DistanceShaping k={k!r} is outside the accepted range [0, 1000] per m")
    if not (math.isfinite(gamma) and 0.0 < gamma <= 1.0):
        raise ValueError(f"DistanceShaping gamma={gamma!r} is outside the accepted range (0, 1]")
    return float(k), float(gamma)


class DistanceShaping(gym.Wrapper):
    """Adds potential-based distance shaping to the reward.

    :param env: a plume env (or a wrapper of one)
    :param k: reward per metre of the potential Phi = -k * distance
    :param gamma: the discount in the shaping term; set it to the agent's gamma
    """

    def __init__(self, env: gym.Env, k: float, gamma: float = 1.0) -> None:
        super().__init__(env)
        plume_env(env)
        self.k, self.gamma = check_shaping(k, gamma)
        self._distance = np.zeros(1)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._distance = column([info], "distance_to_source")
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        after = column([info], "distance_to_source")
        shaped = shaped_rewards(np.array([reward]), self._distance, after, np.array([terminated]), self.k, self.gamma)
        self._distance = after
        return obs, float(shaped[0]), terminated, truncated, info


class VecDistanceShaping(VecEnvWrapper):
    """:class:`DistanceShaping` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv` (rewards stay float32)."""

    def __init__(self, venv: VecEnv, k: float, gamma: float = 1.0) -> None:
        super().__init__(venv)
        plume_env(venv)
        self.k, self.gamma = check_shaping(k, gamma)
        self._distance = np.zeros(venv.num_envs)

    def reset(self) -> VecEnvObs:
        obs = self.venv.reset()
        self._distance = column(self.unwrapped.reset_infos, "distance_to_source")
        return obs

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        after = column(infos, "distance_to_source")
        terminated = dones & ~np.array([bool(info.get("TimeLimit.truncated", False)) for info in infos])
        shaped = shaped_rewards(rewards.astype(np.float64), self._distance, after, terminated, self.k, self.gamma)
        self._distance = after
        ended = np.flatnonzero(dones)
        if ended.size:
            reset_infos = self.unwrapped.reset_infos
            self._distance[ended] = column([reset_infos[i] for i in ended], "distance_to_source")
        return obs, shaped.astype(np.float32), dones, infos
