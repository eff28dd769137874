"""The observation in the frame of the measured mean wind, with range sensors' wall distances (not the paper's eq. 2).

Eq. 2's velocity and wind are in the area's compass frame, so a policy trained with the wind along +x has to learn the
rotation anew for every other direction. This wrapper replaces the observation by what a robot's own sensors give in
the wind's frame, which turns with the wind: rotating the whole episode (wind, source, start, heading) about the
area's centre by a quarter turn leaves it unchanged.

The frame: theta, the direction of a running average of the anemometer's vector reading (``info["wind"]``) with time
constant :data:`MEAN_WIND_SECONDS`; "along" points where the mean wind blows to (downwind), "across" 90 deg
counter-clockwise of it. The average starts from the first reading of an episode the wrapper sees (with the env's
zigzag pre-search, the hand-over after it) and keeps its value over a step whose plume diverged.

| Num | Observation | Min | Max | Unit |
|-----|-------------|-----|-----|------|
| 0 | v cos(psi - theta), velocity along the mean wind | -v | v | m/s |
| 1 | v sin(psi - theta), velocity across it | -v | v | m/s |
| 2 | measured wind along the mean wind | -w sqrt 2 | w sqrt 2 | m/s |
| 3 | measured wind across it (with 2: the wind speed and how far it has swung) | -w sqrt 2 | w sqrt 2 | m/s |
| 4 | delta, as the incoming observation gives it (eq. 2's, or ``LogDelta``'s below this wrapper) | 0 | 1 | - |
| 5 | position along the mean wind, from the area's centre, / half the area's side | -sqrt 2 | sqrt 2 | - |
| 6 | position across it, likewise | -sqrt 2 | sqrt 2 | - |
| 7-10 | distance to the boundary ahead, left, behind and right of the robot / the area's diagonal | 0 | 1 | - |

(w: ``sensor.wind_obs_max``; v: ``robot.speed``.) The wall distances are body-fixed rays, as range sensors on the
robot would measure them: leaving the area is the episode's failure, and the ray ahead says how many steps the current
heading has left while the side rays say which turn leads away from the wall, whatever the wind's angle to the walls
(the position in the wind frame alone locates the walls only for a wind along an axis). Position comes from the robot's
positioning sensor (or odometry from a known start) and the area's bounds.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from sb3_plume.envs.wrappers.base import FeatureMixin, InfoObservationWrapper, VecInfoObservationWrapper, plume_env
from sb3_plume.envs.wrappers.log_delta import DELTA_INDEX

#: Time constant (s) of the mean-wind estimate. Measured by ``research/scripts/mean_wind_time_constant.py`` (fixed
#: points, 16 plumes, 100-400 s after warm-up): the RMS error of the estimated direction at zeta 5 is 28 deg for the
#: raw reading, 17 deg at 20 s and 13 deg at 40 s (zeta 2: 7, 3 and 2.5 deg). The F02 meander is correlated over tens
#: of seconds, so doubling the average gains a few degrees, while at 20 s the estimate follows a turned wind within a
#: minute (e^-3 of the turn left) and the instantaneous reading (columns 2-3) says how far the wind has swung.
MEAN_WIND_SECONDS = 20.0
#: Body-fixed directions (rad from the heading, counter-clockwise) of the range rays: ahead, left, behind, right.
RAY_ANGLES = (0.0, math.pi / 2, math.pi, -math.pi / 2)


def ray_distances(position: np.ndarray, heading: np.ndarray, x_range: tuple[float, float],
                  y_range: tuple[float, float]) -> np.ndarray:
    """(n, 2) positions (m) and (n,) headings (rad) -> (n, 4) distances (m) to the area's boundary along the rays
    :data:`RAY_ANGLES`; 0 for a robot outside the area."""
    (x0, x1), (y0, y1) = x_range, y_range
    angles = heading[:, None] + np.asarray(RAY_ANGLES)[None, :]
    distances = []
    for direction, low, high, coordinate in ((np.cos(angles), x0, x1, position[:, :1]),
                                             (np.sin(angles), y0, y1, position[:, 1:])):
        wall = np.where(direction > 0, high, low)
        with np.errstate(divide="ignore", invalid="ignore"):
            distances.append(np.where(np.abs(direction) > 1e-12, (wall - coordinate) / direction, np.inf))
    inside = (position[:, 0] >= x0) & (position[:, 0] <= x1) & (position[:, 1] >= y0) & (position[:, 1] <= y1)
    return np.where(inside[:, None], np.clip(np.minimum(*distances), 0.0, None), 0.0)


def wind_frame_features(position: np.ndarray, heading: np.ndarray, wind: np.ndarray, mean_wind: np.ndarray,
                        speed: float, x_range: tuple[float, float], y_range: tuple[float, float]) -> np.ndarray:
    """(n, 10) columns 0-3 and 5-10 of the table above (delta, column 4, is the caller's) from positions (m), headings
    (rad), measured winds and mean winds (m/s)."""
    theta = np.arctan2(mean_wind[:, 1], mean_wind[:, 0])
    along = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    across = np.stack([-along[:, 1], along[:, 0]], axis=1)
    centre = np.array([0.5 * (x_range[0] + x_range[1]), 0.5 * (y_range[0] + y_range[1])])
    half_side = 0.5 * (x_range[1] - x_range[0])
    offset = (position - centre) / half_side
    diagonal = math.hypot(x_range[1] - x_range[0], y_range[1] - y_range[0])
    return np.concatenate([
        speed * np.stack([np.cos(heading - theta), np.sin(heading - theta)], axis=1),
        np.stack([np.sum(wind * along, axis=1), np.sum(wind * across, axis=1)], axis=1),
        np.stack([np.sum(offset * along, axis=1), np.sum(offset * across, axis=1)], axis=1),
        ray_distances(position, heading, x_range, y_range) / diagonal,
    ], axis=1)


def wind_frame_space(env: Any, delta_low: float, delta_high: float) -> spaces.Box:
    task = plume_env(env).task_config
    v, w, r = task.robot.speed, task.sensor.wind_obs_max * math.sqrt(2.0), math.sqrt(2.0)
    return spaces.Box(low=np.array([-v, -v, -w, -w, delta_low, -r, -r, 0, 0, 0, 0], dtype=np.float32),
                      high=np.array([v, v, w, w, delta_high, r, r, 1, 1, 1, 1], dtype=np.float32), dtype=np.float32)


class _WindFrameFeature(FeatureMixin):
    def _setup(self, env: Any, n: int) -> None:
        base = plume_env(env)
        config, task = base.plume_config, base.task_config
        if tuple(env.observation_space.shape) != (DELTA_INDEX + 1,):
            raise ValueError(f"WindFrameObservation replaces eq. 2's observation of shape ({DELTA_INDEX + 1},), got "
                             f"{tuple(env.observation_space.shape)}: put wrappers that append components outside it")
        if not math.isclose(config.x_range[1] - config.x_range[0], config.y_range[1] - config.y_range[0]):
            raise ValueError(f"WindFrameObservation needs a square area, not x_range={config.x_range!r}, "
                             f"y_range={config.y_range!r}: the position is scaled by half its side")
        self.x_range, self.y_range, self.speed = config.x_range, config.y_range, task.robot.speed
        self.gain = 1.0 - math.exp(-task.robot.step_seconds / MEAN_WIND_SECONDS)
        self.mean_wind = np.full((n, 2), np.nan)  # each robot's running average of its anemometer (m/s)

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        wind = np.stack([info["wind"] for info in infos]).astype(np.float64)
        if start:
            self.mean_wind[ids] = wind
        else:
            sensed = ~np.array([bool(info.get("plume_diverged", False)) for info in infos])
            self.mean_wind[ids[sensed]] += self.gain * (wind[sensed] - self.mean_wind[ids[sensed]])
        position = np.stack([info["position"] for info in infos]).astype(np.float64)
        heading = np.array([info["heading"] for info in infos], dtype=np.float64)
        return wind_frame_features(position, heading, wind, self.mean_wind[ids], self.speed, self.x_range,
                                   self.y_range)

    def apply(self, obs: np.ndarray, features: np.ndarray) -> np.ndarray:
        delta = obs[:, DELTA_INDEX:DELTA_INDEX + 1]
        return np.concatenate([features[:, :4].astype(np.float32), delta, features[:, 4:].astype(np.float32)], axis=1)


class WindFrameObservation(_WindFrameFeature, InfoObservationWrapper):
    """Replaces the observation by velocity, wind and position in the measured mean wind's frame, delta, and the
    wall distances of four body-fixed range rays (11 components; see the module's table).

    Wrap the paper's eq. 2 observation (optionally with ``LogDelta``, whose delta it keeps); wrappers that append
    components go outside it.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._setup(env, 1)
        space = env.observation_space
        self.observation_space = wind_frame_space(env, space.low[DELTA_INDEX], space.high[DELTA_INDEX])


class VecWindFrameObservation(_WindFrameFeature, VecInfoObservationWrapper):
    """:class:`WindFrameObservation` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`."""

    def __init__(self, venv: VecEnv) -> None:
        space = venv.observation_space
        super().__init__(venv, wind_frame_space(venv, space.low[DELTA_INDEX], space.high[DELTA_INDEX]))
        self._setup(venv, venv.num_envs)
