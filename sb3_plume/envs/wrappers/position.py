"""The robot's position in its observation, scaled to [-1, 1] across the area (not the paper's eq. 2).

The paper's robot has a positioning sensor, but eq. 2 leaves the position out; with it a policy can tell how near
a wall it is. Appends (x - x_centre) / half the area's width and (y - y_centre) / half its height, from
``info["position"]``, clipped: a robot that has just left the area reads the wall it crossed.
"""

from __future__ import annotations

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


def scaled_position(position: np.ndarray, x_range: tuple[float, float], y_range: tuple[float, float]) -> np.ndarray:
    """(n, 2) positions (m) -> (n, 2) positions scaled to [-1, 1] across the area (dimensionless), clipped."""
    (x0, x1), (y0, y1) = x_range, y_range
    return np.stack([np.clip((position[:, 0] - 0.5 * (x0 + x1)) / (0.5 * (x1 - x0)), -1.0, 1.0),
                     np.clip((position[:, 1] - 0.5 * (y0 + y1)) / (0.5 * (y1 - y0)), -1.0, 1.0)], axis=1)


class _PositionFeature(FeatureMixin):
    def _setup(self, env: Any) -> None:
        config = plume_env(env).plume_config
        self.x_range, self.y_range = config.x_range, config.y_range

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        return scaled_position(np.stack([info["position"] for info in infos]), self.x_range, self.y_range)


class ObservePosition(_PositionFeature, InfoObservationWrapper):
    """Appends the robot's scaled position (x, y) in [-1, 1] to the observation."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._setup(env)
        self.observation_space = appended_space(env.observation_space, [-1.0, -1.0], [1.0, 1.0])


class VecObservePosition(_PositionFeature, VecInfoObservationWrapper):
    """:class:`ObservePosition` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv, appended_space(venv.observation_space, [-1.0, -1.0], [1.0, 1.0]))
        self._setup(venv)
