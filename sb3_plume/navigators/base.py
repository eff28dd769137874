"""What every hand-coded navigator shares: the sensing it may use and the conversion to env actions.

A navigator sees only what a robot senses, the ``info`` dict of the env (see
:class:`sb3_plume.envs.PlumeTrackingEnv`): ``position`` (m), ``heading`` (rad), ``wind`` (m/s, measured at
the robot), ``concentration`` (molecules/cm^3), ``detected``, ``time`` (s) and ``time_since_detection``
(s). It never reads ``source``. It returns an absolute heading (rad); :func:`heading_to_action` turns
that into the env's relative action.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

#: Largest turn per step (rad): the env's action [-1, 1] maps to [-pi/2, pi/2].
MAX_TURN = math.pi / 2
#: Keys of the env's ``info`` that no navigator may read: the env's answers and the critic's inputs.
HIDDEN_FROM_NAVIGATORS = ("source", "distance_to_source", "is_success", "privileged_state")


def sensed(info: dict[str, Any]) -> dict[str, Any]:
    """``info`` without what a robot cannot sense (:data:`HIDDEN_FROM_NAVIGATORS`), so no navigator can peek."""
    return {k: v for k, v in info.items() if k not in HIDDEN_FROM_NAVIGATORS}


def wrap_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """``angle`` (rad, a number or an array) wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def heading_to_action(target_heading: float, current_heading: float) -> np.ndarray:
    """Env action that turns from ``current_heading`` toward ``target_heading`` (both rad, CCW from +x).

    The env follows the paper's sign convention: a positive action turns clockwise, so the action is
    ``-wrap(target - current) / (pi/2)``, clipped to [-1, 1] (turns beyond 90 degrees take several steps).
    """
    turn = wrap_angle(target_heading - current_heading)
    return np.array([np.clip(-turn / MAX_TURN, -1.0, 1.0)], dtype=np.float32)


class Navigator(ABC):
    """A hand-coded plume-tracing strategy, stepped once per second from the env's ``info``.

    :param x_range: search-area extent along x (m), known to the robot
    :param y_range: search-area extent along y (m)
    """

    def __init__(self, x_range: tuple[float, float] = (0.0, 100.0), y_range: tuple[float, float] = (-50.0, 50.0)):
        self.x_range = (float(x_range[0]), float(x_range[1]))
        self.y_range = (float(y_range[0]), float(y_range[1]))

    @abstractmethod
    def reset(self, info: dict[str, Any]) -> None:
        """Start a new search from the first sensing ``info`` of an episode."""

    @abstractmethod
    def heading(self, info: dict[str, Any]) -> float:
        """Absolute heading command (rad, CCW from +x) for the next second, given the latest ``info``."""

    def action(self, info: dict[str, Any]) -> np.ndarray:
        """Env action for the latest ``info``."""
        return heading_to_action(self.heading(info), float(info["heading"]))
