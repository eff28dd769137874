"""The plumbing the research aids share: a gymnasium wrapper and its SB3 vector twin that see every info.

An aid defines its features once, as a method over a batch of infos (``features(infos, ids, start)``, one row per
robot of ``ids``; ``start`` on an episode's first info) in a mixin; :class:`InfoObservationWrapper` calls it with
one robot and :class:`VecInfoObservationWrapper` with the rows of a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`,
whose first info of each episode it reads from the base env's ``reset_infos``. Both read the env's static
configuration (``plume_config``, ``task_config``) and its infos, never its state arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn, VecEnvWrapper


def plume_env(env: Any) -> Any:
    """The plume env under ``env`` (a gym env or a VecEnv), whose ``plume_config`` and ``task_config`` the aids read;
    ``TypeError`` if there is none."""
    base = env.unwrapped
    if not (hasattr(base, "plume_config") and hasattr(base, "task_config")):
        raise TypeError(f"{type(base).__name__} is not a plume-tracking env (PlumeTrackingEnv or PlumeTrackingVecEnv)")
    return base


def appended_space(space: spaces.Box, low: Sequence[float], high: Sequence[float]) -> spaces.Box:
    """``space`` with components of bounds ``low``/``high`` appended."""
    return spaces.Box(low=np.concatenate([space.low, np.asarray(low, dtype=np.float32)]),
                      high=np.concatenate([space.high, np.asarray(high, dtype=np.float32)]), dtype=np.float32)


def column(infos: Sequence[dict[str, Any]], key: str) -> np.ndarray:
    """``info[key]`` of each info, stacked (float64)."""
    return np.array([info[key] for info in infos], dtype=np.float64)


class FeatureMixin:
    """What an observation aid defines: its features and how they enter the observation (appended by default)."""

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        """(len(ids), k) float64 features of robots ``ids`` in the states ``infos`` describe (``start``: an
        episode's first info, which restarts any running statistic)."""
        raise NotImplementedError

    def apply(self, obs: np.ndarray, features: np.ndarray) -> np.ndarray:
        """Rows of observations ``obs`` (float32) with ``features`` entered, float32."""
        return np.concatenate([obs, features.astype(np.float32)], axis=-1)


class InfoObservationWrapper(FeatureMixin, gym.Wrapper):
    """A gymnasium wrapper that enters :meth:`features` of each step's info into its observation."""

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._observe(obs, info, start=True), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self._observe(obs, info, start=False), reward, terminated, truncated, info

    def _observe(self, obs: np.ndarray, info: dict[str, Any], start: bool) -> np.ndarray:
        return self.apply(obs[None], self.features([info], np.array([0]), start))[0]


class VecInfoObservationWrapper(FeatureMixin, VecEnvWrapper):
    """The vector twin: enters :meth:`features` into every row, terminal observations included."""

    def __init__(self, venv: VecEnv, observation_space: spaces.Box | None = None) -> None:
        plume_env(venv)
        super().__init__(venv, observation_space=observation_space)

    def reset(self) -> VecEnvObs:
        obs = self.venv.reset()
        ids = np.arange(self.num_envs)
        return self.apply(obs, self.features(self.unwrapped.reset_infos, ids, start=True))

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        features = self.features(infos, np.arange(self.num_envs), start=False)
        ended = np.flatnonzero(dones)
        for i in ended:
            infos[i]["terminal_observation"] = self.apply(infos[i]["terminal_observation"][None], features[i:i + 1])[0]
        if ended.size:
            # The rows of ended episodes hold the next episode's first observation: its features start afresh.
            reset_infos = self.unwrapped.reset_infos
            features[ended] = self.features([reset_infos[i] for i in ended], ended, start=True)
        return self.apply(obs, features), rewards, dones, infos
