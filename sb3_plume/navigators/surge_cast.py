"""Surge / cast: the simplest detection-driven strategy (surge upwind on odour, cast crosswind when lost).

Upwind while odour was sensed within ``lost_time`` s; otherwise crosswind casts of growing length,
alternating sides, centred on the place the plume was lost; after ``max_casts`` fruitless casts, back to
the zigzag.

``wall_margin`` (off by default, so the baseline stays the spec's) turns the robot back from the walls: a
cast leg that would cross a wall within ``wall_margin`` turns to the other side, and a surge that would
reach the upwind wall turns into casting. The env ends an episode that leaves the area as a failure, and
at high turbulence a quarter of surge-cast's failures are such exits (``docs/training.md``). It is a
heuristic, not a guarantee: within about ``wall_margin * sin(cast_upwind)`` of the upwind wall, or in a
corner, both cast sides lead out and the robot can still leave (2 of 150 validation trials at zeta 5 with
6 m). Keep ``wall_margin`` below ``SOURCE_MARGIN + success_radius`` (8 m), or a surge stops short of a
source near the upwind wall.

``overshoot_cast`` (off by default; needs ``wall_margin``) handles the walled navigator's commonest failure at
zeta 5 (``research/findings/navigators.md``): a surge that passes the source 3-8 m to its side runs on to the upwind
wall, and casts that always lean upwind then sweep the odourless strip upwind of the source until time runs
out. Lost at the upwind wall, the robot has passed the source and the plume lies downwind, so from there until
the next detection the cast legs lean ``overshoot_cast`` rad downwind instead.

``first_cast_upwind`` (off by default) leans the first cast leg after a loss further upwind than the later
ones: at low turbulence the plume is mostly lost to its intermittency, with the odour still ahead, so a first
leg that keeps moving upwind costs less time than a crosswind one. Where that leg would lead out of the
area within ``wall_margin`` it falls back to ``cast_upwind``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_plume.navigators.base import Navigator, heading_to_action
from sb3_plume.navigators.zigzag import ZigzagNavigator

#: With ``wall_turn``: how far past the wall's direction the robot turns back into the area (rad).
WALL_TURN_INWARD = math.radians(10.0)


class SurgeCastNavigator(Navigator):
    """Surge upwind on odour, cast crosswind when it is lost.

    :param lost_time: non-detection time (s) after which the surge turns into casting; 2 s, as the moth's
        lambda
    :param first_cast: duration of the first cast leg (s); each later leg is ``cast_growth`` times longer
        than the one before, so the casts sweep both sides of the lost plume ever wider
    :param cast_growth: ratio between successive cast legs
    :param max_casts: legs flown before giving up and zigzagging again
    :param cast_upwind: angle (rad) of a cast leg from pure crosswind, toward upwind (a slight upwind bias
        keeps the robot from drifting down the plume)
    :param wall_margin: None (the spec's navigator), or the distance (m) from a wall at which a surge or cast
        heading toward it is turned back into the area
    :param overshoot_cast: None (casts always lean ``cast_upwind`` upwind), or the angle (rad, in (0, pi/2))
        toward downwind of the cast legs after the robot was lost within ``wall_margin`` of the upwind wall,
        until its next detection
    :param first_cast_upwind: None (every leg leans ``cast_upwind``), or the angle (rad, in [0, pi/2)) from
        pure crosswind toward upwind of the first cast leg after each loss
    :param wall_turn: None (default), or a distance (m): while the robot casts (no odour for ``lost_time``) within
        this distance of a wall and heads out through it, head for the nearer direction along that wall, turned
        10 degrees back into the area (at most a quarter turn per step), whatever the cast wants. The cast's own
        turn there can flip between left and right from one step to the next (its side and overshoot state
        follow the meandering wind); a student copying those labels by least squares learns their mean, no turn,
        and drives out. With ``wall_turn`` the turn there is a function of the position and heading alone
    :param zigzag: keyword arguments of the find-plume :class:`ZigzagNavigator`
    """

    def __init__(self, x_range=(0.0, 100.0), y_range=(-50.0, 50.0), lost_time: float = 2.0,
                 first_cast: float = 4.0, cast_growth: float = 2.0, max_casts: int = 5,
                 cast_upwind: float = math.radians(10.0), wall_margin: float | None = None,
                 overshoot_cast: float | None = None, first_cast_upwind: float | None = None,
                 wall_turn: float | None = None, zigzag: dict[str, Any] | None = None) -> None:
        super().__init__(x_range, y_range)
        if not (lost_time > 0 and first_cast > 0 and cast_growth >= 1 and max_casts >= 1):
            raise ValueError("lost_time and first_cast must be > 0 s, cast_growth >= 1, max_casts >= 1")
        self.lost_time, self.first_cast, self.cast_growth = float(lost_time), float(first_cast), float(cast_growth)
        self.max_casts, self.cast_upwind = int(max_casts), float(cast_upwind)
        half_side = 0.5 * min(self.x_range[1] - self.x_range[0], self.y_range[1] - self.y_range[0])
        if wall_margin is not None and not 0.0 < wall_margin < half_side:
            raise ValueError(f"wall_margin={wall_margin!r} m must be None or lie in (0, {half_side:g})")
        self.wall_margin = None if wall_margin is None else float(wall_margin)
        if overshoot_cast is not None:
            if isinstance(overshoot_cast, bool):
                raise ValueError(f"overshoot_cast={overshoot_cast!r} must be None or an angle in rad, not a bool")
            if self.wall_margin is None:
                raise ValueError("overshoot_cast needs a wall_margin (it acts where the robot nears the upwind wall)")
            if not 0.0 < overshoot_cast < math.pi / 2:
                raise ValueError(f"overshoot_cast={overshoot_cast!r} rad must be None or lie in (0, {math.pi / 2:.4f})")
        self.overshoot_cast = None if overshoot_cast is None else float(overshoot_cast)
        if first_cast_upwind is not None and (isinstance(first_cast_upwind, bool)
                                              or not 0.0 <= first_cast_upwind < math.pi / 2):
            raise ValueError(
                f"first_cast_upwind={first_cast_upwind!r} rad must be None or lie in [0, {math.pi / 2:.4f})")
        self.first_cast_upwind = None if first_cast_upwind is None else float(first_cast_upwind)
        if wall_turn is not None and (isinstance(wall_turn, bool) or not 0.0 < wall_turn < half_side):
            raise ValueError(f"wall_turn={wall_turn!r} m must be None or lie in (0, {half_side:g})")
        self.wall_turn = None if wall_turn is None else float(wall_turn)
        self._overshot = False
        self.zigzag = ZigzagNavigator(x_range, y_range, **(zigzag or {}))
        self.tracking = False
        self._cast = 0
        self._cast_end = 0.0
        self._side = 1

    def reset(self, info: dict[str, Any]) -> None:
        self.zigzag.reset(info)
        self.tracking = False
        self._cast = 0
        self._cast_end = 0.0
        # The side of the casts too: a loss at the upwind wall starts casting without choosing it, and a side left
        # from the trial before made a trial's outcome depend on which trials its worker had run.
        self._side = 1
        self._overshot = False

    def heading(self, info: dict[str, Any]) -> float:
        upwind = math.atan2(-info["wind"][1], -info["wind"][0])
        t, delta = float(info["time"]), float(info["time_since_detection"])
        if info["detected"]:
            self.tracking, self._cast, self._overshot = True, 0, False
        if not self.tracking:
            return self.zigzag.heading(info)
        if delta <= self.lost_time:
            if not self._toward_wall(info, upwind):
                return upwind
            # At the upwind wall the source is not further upwind: search across the wind.
            self._cast, self._cast_end = max(self._cast, 1), t + self.first_cast
        elif self.overshoot_cast is not None and self._toward_wall(info, upwind):
            self._overshot = True  # lost at the upwind wall: the source is behind
        if self._cast == 0 or t >= self._cast_end:
            if self._cast >= self.max_casts:
                self.tracking = False
                self.zigzag.reset(info)
                return self.zigzag.heading(info)
            # The first leg covers first_cast; each later one crosses back over the lost point and beyond.
            length = self.first_cast if self._cast == 0 else self.first_cast * (1 + self.cast_growth) \
                * self.cast_growth ** (self._cast - 1)
            self._side = -self._side if self._cast else 1
            self._cast += 1
            self._cast_end = t + length
        lean = -self.overshoot_cast if self._overshot else self.cast_upwind
        if self._cast == 1 and self.first_cast_upwind is not None and not self._overshot:
            first = upwind + self._side * (math.pi / 2 - self.first_cast_upwind)
            if not self._toward_wall(info, first):
                return first
        heading = upwind + self._side * (math.pi / 2 - lean)
        if self._toward_wall(info, heading):
            self._side = -self._side
            heading = upwind + self._side * (math.pi / 2 - lean)
            if self._overshot and self._toward_wall(info, heading):
                # Both downwind-leaning sides lead out (near the downwind wall): lean upwind again. The upwind-leaning
                # heading keeps the side just chosen, unchecked: if it leads out too, the next step's check turns it
                # (1 m later, inside the 6-m margin). Kept so this stays the teacher the shipped agent learned from.
                self._overshot = False
                heading = upwind + self._side * (math.pi / 2 - self.cast_upwind)
        return heading

    def action(self, info: dict[str, Any]) -> np.ndarray:
        """Env action for the latest ``info``: the target heading's, or while casting with ``wall_turn`` the turn off
        a wall."""
        target = self.heading(info)  # always: it advances the surge and cast state
        if self.wall_turn is not None and self.tracking and float(info["time_since_detection"]) > self.lost_time:
            off_wall = self._heading_off_wall(info)
            if off_wall is not None:
                return heading_to_action(off_wall, float(info["heading"]))
        return heading_to_action(target, float(info["heading"]))

    def _heading_off_wall(self, info: dict[str, Any]) -> float | None:
        """When the robot is within ``wall_turn`` of a wall and heads out through it (the nearest such wall): the
        nearer direction along that wall, turned WALL_TURN_INWARD into the area (rad); None otherwise."""
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        x, y = float(info["position"][0]), float(info["position"][1])
        hx, hy = math.cos(float(info["heading"])), math.sin(float(info["heading"]))
        nearest = None
        for distance, nx, ny in ((x - x0, -1.0, 0.0), (x1 - x, 1.0, 0.0), (y - y0, 0.0, -1.0), (y1 - y, 0.0, 1.0)):
            if distance < self.wall_turn and hx * nx + hy * ny > 0 and (nearest is None or distance < nearest[0]):
                nearest = (distance, nx, ny)
        if nearest is None:
            return None
        _, nx, ny = nearest
        # The sign of (outward normal x heading) says which way the heading lies off the normal: turning on in
        # that sense reaches the wall's direction soonest. Straight at the wall, turn toward the area's centre.
        cross = nx * hy - ny * hx
        if abs(cross) < 1e-9:
            cx, cy = 0.5 * (x0 + x1) - x, 0.5 * (y0 + y1) - y
            cross = nx * cy - ny * cx
        sense = 1.0 if cross >= 0 else -1.0
        along = math.atan2(sense * nx, -sense * ny)  # the normal turned a quarter turn in that sense
        return along + sense * WALL_TURN_INWARD

    def _toward_wall(self, info: dict[str, Any], heading: float) -> bool:
        """Whether ``heading`` (rad) leads out of the area within ``wall_margin`` m (never without a margin)."""
        if self.wall_margin is None:
            return False
        x = float(info["position"][0]) + self.wall_margin * math.cos(heading)
        y = float(info["position"][1]) + self.wall_margin * math.sin(heading)
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        return not (x0 <= x <= x1 and y0 <= y <= y1)
