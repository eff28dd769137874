"""Zigzag plume finding: crosswind legs that bounce off the search-area walls.

Used before the first detection by the env's pre-search, by the moth-inspired and Bayesian navigators,
and as a baseline of its own.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_plume.navigators.base import Navigator


class ZigzagNavigator(Navigator):
    """Legs ``leg_angle`` off the up/downwind direction, alternating side at the crosswind walls.

    Coordinates follow the wind measured at the robot: ``a`` along the wind (grows downwind), ``n``
    across it. Legs run upwind until the robot is within ``margin`` of the upwind wall, then downwind
    until it nears the downwind wall.

    :param leg_angle: angle between a leg and the upwind (or downwind) direction (rad); 70 degrees = legs
        20 degrees off pure crosswind, as the same lab's robot controller
    :param margin: bounce distance inside the area walls (m)
    """

    def __init__(self, x_range=(0.0, 100.0), y_range=(-50.0, 50.0), leg_angle: float = math.radians(70.0),
                 margin: float = 5.0):
        super().__init__(x_range, y_range)
        if not 0.0 < leg_angle < math.pi / 2 + 1e-9:
            raise ValueError(f"leg_angle={leg_angle!r} rad must lie in (0, pi/2]")
        if not 0.0 <= margin < 0.5 * min(self.x_range[1] - self.x_range[0], self.y_range[1] - self.y_range[0]):
            raise ValueError(f"margin={margin!r} m must lie in [0, half the smaller area side)")
        self.leg_angle = float(leg_angle)
        self.margin = float(margin)
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        self._corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        self.side = 1
        self.upwind = True

    def _frame(self, wind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        speed = float(np.hypot(wind[0], wind[1]))
        along = np.asarray(wind, dtype=float) / speed if speed > 1e-9 else np.array([1.0, 0.0])
        return along, np.array([-along[1], along[0]])

    def reset(self, info: dict[str, Any]) -> None:
        along, across = self._frame(info["wind"])
        n = float(np.dot(info["position"], across))
        n_walls = self._corners @ across
        # Start toward the area centre, upwind.
        self.side = 1 if n < 0.5 * (n_walls.min() + n_walls.max()) else -1
        self.upwind = True

    def heading(self, info: dict[str, Any]) -> float:
        along, across = self._frame(info["wind"])
        pos = np.asarray(info["position"], dtype=float)
        a, n = float(pos @ along), float(pos @ across)
        # The area's extent in the wind frame: its corners projected on the two axes.
        a_walls, n_walls = self._corners @ along, self._corners @ across
        if n > n_walls.max() - self.margin:
            self.side = -1
        if n < n_walls.min() + self.margin:
            self.side = 1
        if a < a_walls.min() + self.margin:
            self.upwind = False
        if a > a_walls.max() - self.margin:
            self.upwind = True
        phi = math.atan2(along[1], along[0])  # direction the air moves to
        # With an oblique wind the projected extent is wider than the area: also bounce off the real
        # walls, trying the other side, then the other along-wind sense, then both.
        for flip_side, flip_up in ((False, False), (True, False), (False, True), (True, True)):
            side = -self.side if flip_side else self.side
            upwind = (not self.upwind) if flip_up else self.upwind
            psi = phi + math.pi - side * self.leg_angle if upwind else phi + side * self.leg_angle
            if not self._toward_near_wall(pos, psi):
                self.side, self.upwind = side, upwind
                return psi
        return psi

    def _toward_near_wall(self, pos: np.ndarray, psi: float) -> bool:
        (x0, x1), (y0, y1), m = self.x_range, self.y_range, self.margin
        cx, cy = math.cos(psi), math.sin(psi)
        return (
            (pos[0] < x0 + m and cx < 0) or (pos[0] > x1 - m and cx > 0)
            or (pos[1] < y0 + m and cy < 0) or (pos[1] > y1 - m and cy > 0)
        )
