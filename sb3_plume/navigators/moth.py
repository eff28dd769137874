"""Moth-inspired plume tracing (Li, Farrell, Pang, Arrieta 2006, IEEE T-RO).

Four behaviours arbitrated by priority: a detection always wins (track-in); otherwise the current mode
runs — find the plume (zigzag), track-out (go back behind the last detection point), reacquire (fly a
bowtie around the most-upflow remembered detection point).
"""

from __future__ import annotations

import math
from enum import Enum
from typing import Any

import numpy as np

from sb3_plume.navigators.base import Navigator
from sb3_plume.navigators.zigzag import ZigzagNavigator


class MothMode(Enum):
    FIND = "find"
    TRACK_IN = "track_in"
    TRACK_OUT = "track_out"
    REACQUIRE = "reacquire"


def upflow_unit(wind: np.ndarray) -> np.ndarray:
    """f = -u/|u|: the unit vector pointing upwind (toward where the air comes from)."""
    speed = float(np.hypot(wind[0], wind[1]))
    return -np.asarray(wind, dtype=float) / speed if speed > 1e-9 else np.array([-1.0, 0.0])


def rotate(v: np.ndarray, angle: float) -> np.ndarray:
    """``v`` rotated counter-clockwise by ``angle`` (rad)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


class MothNavigator(Navigator):
    """Find / track-in / track-out / reacquire, the moth-inspired method of [14].

    The values below are **[reconstructed]** (``baselines.md`` §2): they come from a public implementation
    of the same authors' 2005 AUV algorithm, since the full text of [14] was not available.

    :param upflow_offset: beta, heading offset from upflow during track-in (rad); 30 degrees [reconstructed]
    :param lost_time: lambda, non-detection time that ends track-in (s); 2 s [reconstructed, tune 2-5]
    :param track_out_back: L_u, track-out waypoint distance downflow of the last detection point (m); 2 m
    :param track_out_side: L_c, its distance to the side the robot came from (m); 2 m
    :param bowtie_radius: distance of the bowtie vertices from its centre (m); 5 m
    :param bowtie_angles: vertex directions relative to upflow (rad), flown in this order; +15, +165, -15,
        -165 degrees
    :param waypoint_radius: R_wp, a waypoint counts as reached within this distance (m); 1 m
    :param waypoint_timeout: guard: give up a waypoint after this long (s); 15 s, so a waypoint the
        robot cannot reach (outside the area, or circled by a turn-rate limit) never traps it
    :param max_memory: guard: remembered detection points kept for reacquisition, newest first; 5
    :param zigzag: keyword arguments of the find-plume :class:`ZigzagNavigator`
    """

    def __init__(
        self,
        x_range: tuple[float, float] = (0.0, 100.0),
        y_range: tuple[float, float] = (-50.0, 50.0),
        upflow_offset: float = math.radians(30.0),
        lost_time: float = 2.0,
        track_out_back: float = 2.0,
        track_out_side: float = 2.0,
        bowtie_radius: float = 5.0,
        bowtie_angles: tuple[float, ...] = tuple(math.radians(a) for a in (15.0, 165.0, -15.0, -165.0)),
        waypoint_radius: float = 1.0,
        waypoint_timeout: float = 15.0,
        max_memory: int = 5,
        zigzag: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(x_range, y_range)
        for name, value in (("lost_time", lost_time), ("waypoint_radius", waypoint_radius),
                            ("waypoint_timeout", waypoint_timeout), ("bowtie_radius", bowtie_radius)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r} must be a positive number")
        if int(max_memory) < 1:
            raise ValueError(f"max_memory={max_memory!r} must be at least 1")
        self.upflow_offset = float(upflow_offset)
        self.lost_time = float(lost_time)
        self.track_out_back = float(track_out_back)
        self.track_out_side = float(track_out_side)
        self.bowtie_radius = float(bowtie_radius)
        self.bowtie_angles = tuple(float(a) for a in bowtie_angles)
        self.waypoint_radius = float(waypoint_radius)
        self.waypoint_timeout = float(waypoint_timeout)
        self.max_memory = int(max_memory)
        self.zigzag = ZigzagNavigator(x_range, y_range, **(zigzag or {}))
        self.mode = MothMode.FIND
        self.side = 1
        self.last_detection_point = np.zeros(2)
        self.memory: list[np.ndarray] = []
        self._waypoints: list[np.ndarray] = []
        self._waypoint_since = 0.0

    def reset(self, info: dict[str, Any]) -> None:
        self.zigzag.reset(info)
        self.mode = MothMode.FIND
        self.side = 1
        self.memory = []
        self._waypoints = []
        self._waypoint_since = 0.0  # read only while waypoints are set: reset for a clean state, not behaviour
        self.last_detection_point = np.asarray(info["position"], dtype=float).copy()

    def heading(self, info: dict[str, Any]) -> float:
        pos = np.asarray(info["position"], dtype=float)
        f = upflow_unit(info["wind"])
        if info["detected"]:
            self.last_detection_point = pos.copy()
            if self.mode != MothMode.TRACK_IN:
                # Offset toward the side the robot is already heading, so it keeps crossing the plume.
                cross = f[0] * math.sin(info["heading"]) - f[1] * math.cos(info["heading"])
                self.side = 1 if cross > 0 else -1
                self.mode = MothMode.TRACK_IN
        if self.mode == MothMode.TRACK_IN:
            if info["time_since_detection"] <= self.lost_time:
                return math.atan2(f[1], f[0]) + self.side * self.upflow_offset
            self._remember(self.last_detection_point)
            normal = rotate(f, math.pi / 2)
            wp = self.last_detection_point - self.track_out_back * f - self.side * self.track_out_side * normal
            self._start_waypoints(MothMode.TRACK_OUT, [wp], info)
        if self.mode in (MothMode.TRACK_OUT, MothMode.REACQUIRE):
            target = self._next_waypoint(pos, f, info)
            if target is not None:
                return math.atan2(target[1] - pos[1], target[0] - pos[0])
            self.zigzag.reset(info)
            self.mode = MothMode.FIND
        return self.zigzag.heading(info)

    # ------------------------------------------------------------------ waypoints
    def _remember(self, point: np.ndarray) -> None:
        self.memory.insert(0, point.copy())
        del self.memory[self.max_memory:]

    def _start_waypoints(self, mode: MothMode, waypoints: list[np.ndarray], info: dict[str, Any]) -> None:
        self.mode = mode
        self._waypoints = list(waypoints)
        self._waypoint_since = float(info["time"])

    def _bowtie(self, f: np.ndarray) -> list[np.ndarray]:
        """Bowtie around the most-upflow remembered point, which leaves the memory."""
        k = int(np.argmax([float(p @ f) for p in self.memory]))
        centre = self.memory.pop(k)
        return [centre + self.bowtie_radius * rotate(f, a) for a in self.bowtie_angles]

    def _next_waypoint(self, pos: np.ndarray, f: np.ndarray, info: dict[str, Any]) -> np.ndarray | None:
        """Current waypoint, advancing past reached or timed-out ones; None once the memory is exhausted."""
        while True:
            if self._waypoints:
                wp = self._waypoints[0]
                reached = float(np.hypot(*(wp - pos))) < self.waypoint_radius
                timed_out = float(info["time"]) - self._waypoint_since >= self.waypoint_timeout
                if not (reached or timed_out):
                    return wp
                self._waypoints.pop(0)
                self._waypoint_since = float(info["time"])
                continue
            # Track-out done, or a bowtie ended without a detection: reacquire around the next point.
            if not self.memory:
                return None
            self._start_waypoints(MothMode.REACQUIRE, self._bowtie(f), info)
