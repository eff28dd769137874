"""Residual control: the agent's action corrects a hand-coded navigator that rides along (Silver et al. 2018).

The navigator is reset with the episode's first info and fed every info the robot senses, so it follows the
trajectory the robot executed. The env executes clip(gate * agent's action + navigator's action, -1, 1), and the
observation ends with the navigator's action (one more component, in [-1, 1]), so an agent that outputs 0 is the
navigator. The gate is 1 where the correction counts and 0 where the navigator acts alone:

- ``after_detection``: only once odour has been detected in the episode (the navigator alone searches for the
  plume, so RL changes the tracking and not a search that must find narrow and wide plumes alike);
- ``wall_margin`` (m): only farther than this from every wall, where the navigator's own wall rules would turn back;
- ``delay`` (s): only from this many seconds after the start, or from the episode's first detection if that comes
  sooner (a delay longer than the episode: from the first detection only).

The gates read ``info["time"]``, ``info["time_since_detection"]`` and ``info["wall_distance"]`` of the state the
action is taken in.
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
    column,
    plume_env,
)
from sb3_plume.navigators import NAVIGATOR_CLASSES, build_navigator
from sb3_plume.navigators.base import sensed


def check_navigator_spec(spec: Any, option: str = "navigator") -> dict[str, Any]:
    """``spec`` as ``{"method": NAME, "kwargs": {...}}``, checked by building its navigator once; the ``ValueError``
    names ``option``.

    :param spec: a mapping with ``method`` (a hand-coded navigator's CLI name, e.g. ``"surge-cast"``) and optional
        ``kwargs`` (its constructor arguments, angles in rad)
    """
    if not isinstance(spec, dict) or set(spec) - {"method", "kwargs"} or "method" not in spec:
        raise ValueError(f"{option}={spec!r} must be a mapping {{'method': NAME, 'kwargs': {{...}}}} with NAME one "
                         f"of {', '.join(NAVIGATOR_CLASSES)}")
    kwargs = spec.get("kwargs") or {}
    if not isinstance(kwargs, dict):
        raise ValueError(f"{option} kwargs={kwargs!r} must be a mapping of navigator arguments")
    try:
        build_navigator(str(spec["method"]), **kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{option}={spec!r}: {exc}") from exc
    return {"method": str(spec["method"]), "kwargs": dict(kwargs)}


class RidingNavigators:
    """One hand-coded navigator per robot, riding along with it.

    :param n: number of robots
    :param spec: see :func:`check_navigator_spec`
    :param x_range: the search area along x (m), known to the navigator
    :param y_range: the search area along y (m)
    """

    def __init__(self, n: int, spec: dict[str, Any], x_range: tuple[float, float],
                 y_range: tuple[float, float]) -> None:
        self.spec = check_navigator_spec(spec)
        kwargs = {"x_range": tuple(x_range), "y_range": tuple(y_range), **self.spec["kwargs"]}
        self.navigators = [build_navigator(self.spec["method"], **kwargs) for _ in range(int(n))]

    def begin(self, i: int, info: dict[str, Any]) -> np.ndarray:
        """Reset robot ``i``'s navigator on its episode's first ``info``; its action there."""
        self.navigators[i].reset(sensed(info))
        return self.action(i, info)

    def action(self, i: int, info: dict[str, Any]) -> np.ndarray:
        """Robot ``i``'s navigator action in the state ``info`` describes, clipped to [-1, 1] (the navigator steps)."""
        action = np.asarray(self.navigators[i].action(sensed(info)), dtype=np.float32).reshape(-1)
        return np.clip(action, -1.0, 1.0)


def residual_gates(time: np.ndarray, time_since_detection: np.ndarray, wall_distance: np.ndarray,
                   after_detection: bool, wall_margin: float, delay: float) -> np.ndarray:
    """Per robot, 1.0 where the agent's correction counts and 0.0 where its navigator acts alone (float32), from the
    time (s), the time since the last detection (s, inf before any) and the distance to the nearest wall (m)."""
    gates = np.ones(len(time), dtype=np.float32)
    if after_detection or delay > 0:
        detected = np.isfinite(time_since_detection)
        gates *= detected if after_detection else detected | (time >= delay - 1e-9)
    if wall_margin > 0:
        gates *= wall_distance > wall_margin
    return gates


def residual_actions(actions: np.ndarray, navigator_actions: np.ndarray, infos: Sequence[dict[str, Any]],
                     gate: dict[str, Any]) -> np.ndarray:
    """(n, 1) env actions clip(gate * agent's + navigator's, -1, 1), float32, in the states ``infos`` describe."""
    gates = residual_gates(column(infos, "time"), column(infos, "time_since_detection"),
                           column(infos, "wall_distance"), **gate)
    return np.clip(gates[:, None] * actions + navigator_actions, -1.0, 1.0)


class _ResidualFeature(FeatureMixin):
    def _setup(self, env: Any, n: int, navigator: dict[str, Any], after_detection: bool, wall_margin: float,
               delay: float) -> None:
        config = plume_env(env).plume_config
        self.navigator_spec = check_navigator_spec(navigator)
        half_side = 0.5 * min(config.x_range[1] - config.x_range[0], config.y_range[1] - config.y_range[0])
        if not (math.isfinite(wall_margin) and 0.0 <= wall_margin < half_side):
            raise ValueError(f"ResidualControl wall_margin={wall_margin!r} must be in [0, {half_side:g}) m")
        # A delay past the episode's end is allowed: a shorter evaluation of an agent trained with it then opens the
        # gate at the first detection only.
        if not (math.isfinite(delay) and delay >= 0.0):
            raise ValueError(f"ResidualControl delay={delay!r} must be a finite number of seconds >= 0")
        self.gate = {"after_detection": bool(after_detection), "wall_margin": float(wall_margin),
                     "delay": float(delay)}
        self.riding = RidingNavigators(n, self.navigator_spec, config.x_range, config.y_range)
        self.navigator_actions = np.zeros((n, 1), dtype=np.float32)  # each navigator's action in the current state
        self.current_infos: list[dict[str, Any]] = [{} for _ in range(n)]  # the state each action is taken in

    def features(self, infos: Sequence[dict[str, Any]], ids: np.ndarray, start: bool) -> np.ndarray:
        step = self.riding.begin if start else self.riding.action
        for i, info in zip(ids, infos, strict=True):
            self.navigator_actions[i] = step(int(i), info)
            self.current_infos[i] = info
        return self.navigator_actions[ids].astype(np.float64)


class ResidualControl(_ResidualFeature, InfoObservationWrapper):
    """Makes the agent a correction of a riding navigator; its action ends the observation.

    :param env: a plume env (or a wrapper of one)
    :param navigator: ``{"method": "surge-cast", "kwargs": {...}}``: any hand-coded navigator and its arguments
    :param after_detection: the correction counts only once odour has been detected in the episode
    :param wall_margin: the correction counts only farther than this from every wall (m); 0: everywhere
    :param delay: the correction counts only from this many seconds after the start or the first detection (s)
    """

    def __init__(self, env: gym.Env, navigator: dict[str, Any], after_detection: bool = False,
                 wall_margin: float = 0.0, delay: float = 0.0) -> None:
        super().__init__(env)
        self._setup(env, 1, navigator, after_detection, wall_margin, delay)
        self.observation_space = appended_space(env.observation_space, [-1.0], [1.0])

    def step(self, action):
        action = np.asarray(action, dtype=np.float32).reshape(1, 1)
        executed = residual_actions(action, self.navigator_actions, self.current_infos, self.gate)
        return super().step(executed[0])


class VecResidualControl(_ResidualFeature, VecInfoObservationWrapper):
    """:class:`ResidualControl` for a :class:`~sb3_plume.envs.PlumeTrackingVecEnv` (a navigator per robot)."""

    def __init__(self, venv: VecEnv, navigator: dict[str, Any], after_detection: bool = False,
                 wall_margin: float = 0.0, delay: float = 0.0) -> None:
        super().__init__(venv, appended_space(venv.observation_space, [-1.0], [1.0]))
        self._setup(venv, venv.num_envs, navigator, after_detection, wall_margin, delay)

    def step_async(self, actions: np.ndarray) -> None:
        actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, 1)
        self.venv.step_async(residual_actions(actions, self.navigator_actions, self.current_infos, self.gate))
