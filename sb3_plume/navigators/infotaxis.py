"""Infotaxis (Vergassola, Villermaux, Shraiman 2007, Nature 445:406).

A posterior over source cells is updated from binary hits with the windy 2-D encounter-rate model of
VVS07; each second the robot takes the move that minimises the expected entropy of the posterior.
Beyond the paper: an extra baseline.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.special import k0

from sb3_plume.navigators.base import Navigator
from sb3_plume.navigators.zigzag import ZigzagNavigator

#: Probability floor, so one observation never rules a cell out for good.
P_FLOOR = 1e-300


def entropy(p: np.ndarray, axis: int | None = None) -> np.ndarray:
    """Shannon entropy (nats) of the normalised distribution(s) ``p``."""
    return -np.sum(p * np.log(np.maximum(p, P_FLOOR)), axis=axis)


class InfotaxisNavigator(Navigator):
    """Move to minimise the expected posterior entropy (VVS07 eq. 1).

    Encounter rate of the robot at r with the source at r0 (wind speed V measured at the robot):
    ``lam = sqrt(D tau / (1 + V^2 tau / (4 D)))``,
    ``R(r|r0) = Re / ln(lam/a) * exp(V dx_dw / (2 D)) * K0(|r - r0| / lam)`` with dx_dw the downwind offset
    of r from r0, and P(hit | r0) = 1 - exp(-R dt). The defaults give a crosswind plume width
    sqrt(x lam) of about 11 m at 30 m downwind and P(hit) of about 0.35 per second on the axis 10-50 m
    downwind, matching the simulator's plume at zeta 2-5 (``baselines.md`` §4 ranges).

    :param cell: grid cell size (m)
    :param diffusivity: D, effective turbulent diffusivity (m^2/s); 2 (range 1-2)
    :param lifetime: tau, particle lifetime (s); 200 (range 100-400)
    :param sensor_radius: a, sensor size (m); 0.3 (range 0.2-0.5)
    :param emission_rate: Re, scaled emission rate (1/s); 3, sets P(hit) on the axis
    :param capture_radius: the source is found within this distance (m); the env's 3-m success radius
    :param n_directions: candidate compass directions (4 or 8); only those within the env's 90-degree turn
        limit of the current heading are considered, so the chosen move is the one executed
    :param zigzag_until_detection: zigzag (updating the posterior) until the first hit, as the other
        baselines do, rather than infotaxis from a flat prior
    :param step: distance of one move (m): v * dt
    :param dt: time per move (s)
    :param zigzag: keyword arguments of the find-plume :class:`ZigzagNavigator`
    """

    def __init__(self, x_range=(0.0, 100.0), y_range=(-50.0, 50.0), cell: float = 2.0, diffusivity: float = 2.0,
                 lifetime: float = 200.0, sensor_radius: float = 0.3, emission_rate: float = 3.0,
                 capture_radius: float = 3.0, n_directions: int = 8, zigzag_until_detection: bool = True,
                 step: float = 1.0, dt: float = 1.0, zigzag: dict[str, Any] | None = None) -> None:
        super().__init__(x_range, y_range)
        if n_directions not in (4, 8):
            raise ValueError(f"n_directions={n_directions!r} must be 4 or 8")
        for name, value in (("cell", cell), ("diffusivity", diffusivity), ("lifetime", lifetime),
                            ("sensor_radius", sensor_radius), ("emission_rate", emission_rate)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name}={value!r} must be a positive number")
        self.D, self.tau = float(diffusivity), float(lifetime)
        self.a, self.Re = float(sensor_radius), float(emission_rate)
        self.capture_radius, self.step, self.dt = float(capture_radius), float(step), float(dt)
        self.zigzag_until_detection = bool(zigzag_until_detection)
        nx = int(round((self.x_range[1] - self.x_range[0]) / cell))
        ny = int(round((self.y_range[1] - self.y_range[0]) / cell))
        xc = self.x_range[0] + (np.arange(nx) + 0.5) * (self.x_range[1] - self.x_range[0]) / nx
        yc = self.y_range[0] + (np.arange(ny) + 0.5) * (self.y_range[1] - self.y_range[0]) / ny
        gx, gy = np.meshgrid(xc, yc, indexing="ij")
        self.cells = np.stack([gx.ravel(), gy.ravel()], axis=1)  # (M, 2) cell centres (m)
        self.directions = np.arange(n_directions) * (2.0 * math.pi / n_directions)
        self.zigzag = ZigzagNavigator(x_range, y_range, **(zigzag or {}))
        self.p = np.full(len(self.cells), 1.0 / len(self.cells))
        self.detected_once = False

    def reset(self, info: dict[str, Any]) -> None:
        self.p = np.full(len(self.cells), 1.0 / len(self.cells))
        self.zigzag.reset(info)
        self.detected_once = False

    def entropy(self) -> float:
        """Entropy of the current posterior (nats)."""
        return float(entropy(self.p))

    # ------------------------------------------------------------------ model
    def hit_probability(self, positions: np.ndarray, wind: np.ndarray) -> np.ndarray:
        """P(hit in dt | source in each cell) for robots at ``positions`` (K, 2) m: shape (K, M)."""
        speed = float(np.hypot(wind[0], wind[1]))
        downwind = np.asarray(wind, dtype=float) / speed if speed > 1e-9 else np.array([1.0, 0.0])
        lam = math.sqrt(self.D * self.tau / (1.0 + speed**2 * self.tau / (4.0 * self.D)))
        d = positions[:, None, :] - self.cells[None, :, :]               # r - r0
        dist = np.maximum(np.hypot(d[..., 0], d[..., 1]), self.a)        # K0 diverges at 0: the sensor size
        along = d @ downwind                                             # downwind offset of r from r0
        scale = self.Re / math.log(max(lam / self.a, 1.0 + 1e-6))
        rate = scale * np.exp(speed * along / (2 * self.D)) * k0(dist / lam)
        return -np.expm1(-rate * self.dt)

    def _capture_mask(self, positions: np.ndarray) -> np.ndarray:
        d = positions[:, None, :] - self.cells[None, :, :]
        return (d[..., 0] ** 2 + d[..., 1] ** 2) < self.capture_radius**2

    def update(self, position: np.ndarray, detected: bool, wind: np.ndarray) -> None:
        """Bayes step for the observation at ``position`` (m); the source is not within the capture radius."""
        pos = np.asarray(position, dtype=float)[None, :]
        p_hit = self.hit_probability(pos, wind)[0]
        p = self.p * (p_hit if detected else 1.0 - p_hit)
        p[self._capture_mask(pos)[0]] = 0.0
        total = p.sum()
        self.p = np.maximum(p / total, P_FLOOR) if total > 0 else np.full_like(p, 1.0 / p.size)
        self.p /= self.p.sum()

    def expected_entropy(self, positions: np.ndarray, wind: np.ndarray) -> np.ndarray:
        """Expected posterior entropy (nats) after moving to each of ``positions`` (K, 2): VVS07 eq. 1."""
        p_hit = self.hit_probability(positions, wind)                   # (K, M)
        captured = self._capture_mask(positions)
        # The "found" branch has entropy 0; hit and miss share the mass outside the capture zone.
        rest = np.where(captured, 0.0, self.p[None, :])
        branches = []
        for like in (p_hit, 1.0 - p_hit):
            joint = rest * like
            mass = joint.sum(axis=1)
            post = joint / np.maximum(mass, P_FLOOR)[:, None]
            branches.append(mass * entropy(post, axis=1))
        return branches[0] + branches[1]

    # ------------------------------------------------------------------ steering
    def heading(self, info: dict[str, Any]) -> float:
        pos = np.asarray(info["position"], dtype=float)
        wind = np.asarray(info["wind"], dtype=float)
        self.update(pos, bool(info["detected"]), wind)
        self.detected_once = self.detected_once or bool(info["detected"])
        if self.zigzag_until_detection and not self.detected_once:
            return self.zigzag.heading(info)
        turns = np.angle(np.exp(1j * (self.directions - float(info["heading"]))))
        options = self.directions[np.abs(turns) <= math.pi / 2 + 1e-9]
        targets = pos[None, :] + self.step * np.stack([np.cos(options), np.sin(options)], axis=1)
        (x0, x1), (y0, y1) = self.x_range, self.y_range
        inside = (targets[:, 0] > x0) & (targets[:, 0] < x1) & (targets[:, 1] > y0) & (targets[:, 1] < y1)
        if inside.any():
            options, targets = options[inside], targets[inside]
        return float(options[int(np.argmin(self.expected_entropy(targets, wind)))])
