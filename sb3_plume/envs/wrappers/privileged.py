"""The privileged state of an asymmetric critic, ``info["privileged_state"]``, computed only by this wrapper.

What decides the return but is hidden from the observation, for a critic in simulation (never for a policy): the
source relative to the robot, the robot's position, the time left, zeta and the distance to the nearest wall, each
dimensionless (:data:`PRIVILEGED_STATE_NAMES`). The algorithm reads it by key, from the step infos and from the base
VecEnv's ``reset_infos`` (the vector twin writes it into those dicts in place).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvObs, VecEnvStepReturn, VecEnvWrapper

from sb3_plume.envs.wrappers.base import column, plume_env
from sb3_plume.envs.wrappers.position import scaled_position
from sb3_plume.simulator.config import ZETA_MAX

#: Components of ``info["privileged_state"]``, all dimensionless: source_dx, source_dy: source minus robot position
#: over the area's half width / half height (about [-2, 2]); x, y: the robot's position scaled to [-1, 1] across the
#: area; time_left: (T - t) / T in [0, 1], T the episode's time limit and t the time since the start (pre-search
#: included); zeta: the plume's turbulence over ZETA_MAX; wall_distance: distance to the nearest wall over half the
#: area's shorter side, in [0, 1].
PRIVILEGED_STATE_NAMES = ("source_dx", "source_dy", "x", "y", "time_left", "zeta", "wall_distance")
#: Its size, the ``privileged_state_dim`` of a policy that reads it.
PRIVILEGED_STATE_DIM = len(PRIVILEGED_STATE_NAMES)


def privileged_states(infos: Sequence[dict[str, Any]], x_range: tuple[float, float], y_range: tuple[float, float],
                      time_limit: float) -> np.ndarray:
    """(n, 7) float32 :data:`PRIVILEGED_STATE_NAMES` of the states ``infos`` describe (``position``, ``source`` in m,
    ``time`` in s, ``zeta``, ``wall_distance`` in m), in an area of ``x_range`` x ``y_range`` (m) with episodes of
    ``time_limit`` s."""
    (x0, x1), (y0, y1) = x_range, y_range
    half_w, half_h = 0.5 * (x1 - x0), 0.5 * (y1 - y0)
    position, source = np.stack([i["position"] for i in infos]), np.stack([i["source"] for i in infos])
    x, y = position[:, 0], position[:, 1]
    wall = column(infos, "wall_distance") / min(half_w, half_h)
    scaled = scaled_position(position, x_range, y_range)
    return np.stack([(source[:, 0] - x) / half_w, (source[:, 1] - y) / half_h, scaled[:, 0], scaled[:, 1],
                     np.clip((time_limit - column(infos, "time")) / time_limit, 0.0, 1.0),
                     column(infos, "zeta") / ZETA_MAX, np.clip(wall, 0.0, 1.0)], axis=1).astype(np.float32)


class _PrivilegedState:
    def _setup(self, env: Any) -> None:
        base = plume_env(env)
        self.area = (base.plume_config.x_range, base.plume_config.y_range)
        self.time_limit = base.task_config.max_episode_seconds

    def _add(self, infos: Sequence[dict[str, Any]]) -> None:
        for info, state in zip(infos, privileged_states(infos, *self.area, self.time_limit), strict=True):
            info["privileged_state"] = state


class PrivilegedState(_PrivilegedState, gym.Wrapper):
    """Adds ``info["privileged_state"]`` at reset and at every step."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._setup(env)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self._add([info])
        return obs, info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._add([info])
        return obs, reward, terminated, truncated, info


class VecPrivilegedState(_PrivilegedState, VecEnvWrapper):
    """:class:`PrivilegedState` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv`: step infos and the base env's
    ``reset_infos`` (in place)."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self._setup(venv)

    def reset(self) -> VecEnvObs:
        obs = self.venv.reset()
        self._add(self.unwrapped.reset_infos)
        return obs

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, dones, infos = self.venv.step_wait()
        self._add(infos)
        reset_infos = self.unwrapped.reset_infos
        ended = np.flatnonzero(dones)
        if ended.size:
            self._add([reset_infos[i] for i in ended])
        return obs, rewards, dones, infos
