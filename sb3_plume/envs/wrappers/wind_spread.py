"""How much the measured wind direction has wandered recently (not the paper's eq. 2).

Appends the circular standard deviation sqrt(-2 ln R) (rad, clipped to [0, pi]) of a running average of the unit
measured wind vector (``info["wind"]``) with time constant :data:`WIND_SPREAD_SECONDS`, R its length. Turbulence
widens the plume by swinging the wind, so this says how wide a plume to search for before any odour is met; a
recurrent policy could learn the same sum, but not over the hundred-odd seconds before a first detection from
48-step training windows.

The average starts at the hand-over, the first info after ``reset``: with the env's zigzag pre-search the readings
taken during it are not in it (no shipped agent combines the two: rtd3_residual_plume acts from the start, with
``zigzag_presearch=False``). A step whose plume diverged (``info["plume_diverged"]``) keeps its last average, as the
env keeps its last readings.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from sb3_plume.envs.wrappers.base import (
    FeatureMixin,
    InfoObservationWrapper,
    VecInfoObservationWrapper,
    appended_space,
    plume_env,
)

#: Time constant (s) of the running average: long enough that a minute of readings tells zeta = 2 from zeta = 5 in
#: most episodes (medians 0.10 and 0.42 rad at 60 s, AUC 0.94), short enough to say something in the first
#: half-minute.
WIND_SPREAD_SECONDS = 40.0


def unit_wind(wind: np.ndarray) -> np.ndarray:
    """(n, 2) measured winds (m/s) -> their unit vectors."""
    return wind / np.maximum(np.linalg.norm(wind, axis=1, keepdims=True), 1e-9)


def averaged_direction(mean: np.ndarray, wind: np.ndarray, gain: float) -> np.ndarray:
    """One step of the running average of unit wind vectors: mean + gain (unit - mean)."""
    return mean + gain * (unit_wind(wind) - mean)


def circular_spread(mean: np.ndarray) -> np.ndarray:
    """(n, 2) averaged unit vectors -> circular standard deviation sqrt(-2 ln R) (rad) in [0, pi]."""
    length = np.clip(np.nan_to_num(np.linalg.norm(mean, axis=1), nan=1.0), 1e-12, 1.0)
    return np.minimum(np.sqrt(-2.0 * np.log(length)), math.pi)


class _WindSpreadFeature(FeatureMixin):
    def _setup(self, env: Any, n: int) -> None:
        step = plume_env(env).task_config.robot.step_seconds
        self.gain = 1.0 - math.exp(-step / WIND_SPREAD_SECONDS)
        self.mean = np.full((n, 2), np.nan)  # the running average of each robot's unit wind vector

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        wind = np.stack([info["wind"] for info in infos]).astype(np.float64)
        if start:
            self.mean[ids] = unit_wind(wind)
        else:
            sensed = ~np.array([bool(info.get("plume_diverged", False)) for info in infos])
            self.mean[ids[sensed]] = averaged_direction(self.mean[ids[sensed]], wind[sensed], self.gain)
        return circular_spread(self.mean[ids])[:, None]


class ObserveWindSpread(_WindSpreadFeature, InfoObservationWrapper):
    """Appends the spread (rad) of the recent wind direction to the observation."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._setup(env, 1)
        self.observation_space = appended_space(env.observation_space, [0.0], [math.pi])


class VecObserveWindSpread(_WindSpreadFeature, VecInfoObservationWrapper):
    """:class:`ObserveWindSpread` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv, appended_space(venv.observation_space, [0.0], [math.pi]))
        self._setup(venv, venv.num_envs)
