"""delta, the time since the last detection, on a log scale with its own delta_max (not the paper's eq. 2).

Replaces the observation's delta component (eq. 2's fifth, linear min(delta, delta_max) / delta_max) by
log(1 + min(delta, delta_max) / 1 s) / log(1 + delta_max / 1 s), from ``info["time_since_detection"]``: it spends as
much of [0, 1] on the first seconds after a loss (where surge-and-cast decisions fall: 3 s is 0.03 linearly, 0.30 in
log with delta_max = 100 s) as on minutes; 1 before the first detection either way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from sb3_plume.envs.wrappers.base import FeatureMixin, InfoObservationWrapper, VecInfoObservationWrapper, column

#: Index of delta in eq. 2's observation (vx, vy, ux, uy, delta); wrappers append after it.
DELTA_INDEX = 4


def log_delta(time_since_detection: np.ndarray, delta_max: float) -> np.ndarray:
    """delta (s, +inf before any detection) -> log(1 + min(delta, delta_max)) / log(1 + delta_max), in [0, 1]."""
    return np.log1p(np.minimum(time_since_detection, delta_max)) / math.log1p(delta_max)


def check_delta_max(delta_max: float) -> float:
    if not (math.isfinite(delta_max) and 0.0 < delta_max <= 1e6):
        raise ValueError(f"LogDelta delta_max={delta_max!r} is outside the accepted range (0, 1000000] s")
    return float(delta_max)


class _LogDeltaFeature(FeatureMixin):
    delta_max: float

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        return log_delta(column(infos, "time_since_detection"), self.delta_max)[:, None]

    def apply(self, obs: np.ndarray, features: np.ndarray) -> np.ndarray:
        obs = obs.copy()
        obs[:, DELTA_INDEX] = features[:, 0]
        return obs


class LogDelta(_LogDeltaFeature, InfoObservationWrapper):
    """Observes delta on a log scale.

    :param env: a plume env (or a wrapper of one)
    :param delta_max: delta saturates at this many seconds (the env's own ``sensor.delta_max`` is not used)
    """

    def __init__(self, env: gym.Env, delta_max: float = 100.0) -> None:
        super().__init__(env)
        self.delta_max = check_delta_max(delta_max)


class VecLogDelta(_LogDeltaFeature, VecInfoObservationWrapper):
    """:class:`LogDelta` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`."""

    def __init__(self, venv: VecEnv, delta_max: float = 100.0) -> None:
        super().__init__(venv)
        self.delta_max = check_delta_max(delta_max)
