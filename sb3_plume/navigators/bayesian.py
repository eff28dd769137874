"""Bayesian-inference source map (Pang & Farrell 2006, IEEE T-SMC-B).

A posterior over source cells is updated every second from detections and non-detections, using the
wind measured over the last ``history`` seconds to predict where odour released from each cell could be
now. The robot zigzags until its first detection, then follows an 8-neighbour value iteration on the
posterior. The values the sources leave open (beta, the history length, the steering) were chosen on the
validation protocol (random starts and sources); ``docs/calibration.md`` has the measurements.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sb3_plume.navigators.base import Navigator
from sb3_plume.navigators.zigzag import ZigzagNavigator

#: Smallest probability kept in log space, so a cell is never ruled out for good by one observation.
LOG_FLOOR = math.log(1e-300)


class SourceMap:
    """Posterior b_i over M = nx * ny source cells from binary detections (update equations of [19]).

    For a release at hypothetical time l from cell i, the filament is at cell i + s_l after the advection
    s_l = sum_{q=l}^{k-1} u_q dt, spread by a Gaussian of variance tau_l (sigma_x^2, sigma_y^2), tau_l =
    (k - l) dt. The chance it covers the robot's cell j is
    p_ijl = Lx Ly / (2 pi tau_l sx sy) exp(-(xj-xi-s_lx)^2 / (2 tau_l sx^2) - (yj-yi-s_ly)^2 / (2 tau_l sy^2)),
    clipped to 1, and kappa_ij = prod_l (1 - beta p_ijl) is the chance of no detection in j. Every
    (i, l) pair is evaluated at once; the Gaussian is separable, so the exponentials cost (nx + ny) * h.

    :param x_range: area extent along x (m)
    :param y_range: area extent along y (m)
    :param shape: cells (nx, ny); 40 x 25 (2.5 m x 4 m cells) as the group uses
    :param sigma: (sigma_x, sigma_y), plume spread per unit time (m/sqrt(s)); default = the cell size, as in
        [19]'s restatement by Wang, Pang, Li 2021
    :param beta: P(detect | filament present) [reconstructed, range 0.1-0.9]; 0.1, chosen on validation: the
        plume at zeta = 5 is detected on only ~20 % of the seconds on its axis, so a present filament is
        rarely detected and non-detections are weak evidence
    :param history: h, the flow-history length (s) [reconstructed: ~100 s]; longer changes nothing, since
        releases older than 100 s add p <= 1 / (200 pi) each
    :param dt: time between updates (s)
    :param pad_history: False (default) keeps the restatement's release window t_l = max(0, k - h + 1):
        only releases since the robot's first wind reading. True: until h s of wind have been measured,
        assume the first measured wind blew for the missing seconds, so that releases from before the start
        are hypothesised too. The source emits all along, and without them a detection in the first
        seconds rules out every cell farther upwind than the few measured seconds of wind can carry odour;
        beyond the sources, measured in ``docs/calibration.md``
    """

    def __init__(self, x_range=(0.0, 100.0), y_range=(-50.0, 50.0), shape: tuple[int, int] = (40, 25),
                 sigma: tuple[float, float] | None = None, beta: float = 0.1, history: int = 100,
                 dt: float = 1.0, pad_history: bool = False) -> None:
        if not 0.0 < beta < 1.0:
            raise ValueError(f"beta={beta!r} must lie in (0, 1)")
        if int(history) < 1:
            raise ValueError(f"history={history!r} must be at least 1 s")
        nx, ny = int(shape[0]), int(shape[1])
        self.cell = ((x_range[1] - x_range[0]) / nx, (y_range[1] - y_range[0]) / ny)
        self.sigma = tuple(map(float, sigma)) if sigma is not None else self.cell
        self.beta, self.history, self.dt = float(beta), int(history), float(dt)
        self.pad_history = bool(pad_history)
        self.xc = x_range[0] + (np.arange(nx) + 0.5) * self.cell[0]
        self.yc = y_range[0] + (np.arange(ny) + 0.5) * self.cell[1]
        self.log_b = np.full((nx, ny), -math.log(nx * ny))
        self._winds: list[np.ndarray] = []

    @property
    def shape(self) -> tuple[int, int]:
        return self.log_b.shape

    def reset(self) -> None:
        self.log_b[:] = -math.log(self.log_b.size)
        self._winds = []

    def posterior(self) -> np.ndarray:
        """b, shape (nx, ny), summing to 1."""
        return np.exp(self.log_b)

    def most_probable(self) -> np.ndarray:
        """Centre (m) of the most probable cell."""
        ix, iy = np.unravel_index(int(np.argmax(self.log_b)), self.log_b.shape)
        return np.array([self.xc[ix], self.yc[iy]])

    def log_no_detection(self, position: np.ndarray) -> np.ndarray:
        """log kappa_ij for the robot at ``position`` (m) given the stored wind history, shape (nx, ny)."""
        if not self._winds:
            return np.zeros(self.log_b.shape)
        winds = np.asarray(self._winds[::-1])                 # u_{k-1}, u_{k-2}, ... (newest first)
        s = np.cumsum(winds, axis=0) * self.dt                # s_l for l = k-1, k-2, ...: advection since release
        tau = np.arange(1, len(winds) + 1) * self.dt          # tau_l = (k - l) dt
        sx, sy = self.sigma
        dx = position[0] - self.xc[:, None] - s[None, :, 0]  # (nx, h)
        dy = position[1] - self.yc[:, None] - s[None, :, 1]  # (ny, h)
        gx = np.exp(-dx * dx / (2.0 * tau * sx * sx))
        gy = np.exp(-dy * dy / (2.0 * tau * sy * sy))
        scale = self.cell[0] * self.cell[1] / (2.0 * math.pi * tau * sx * sy)
        p = np.minimum(scale * gx[:, None, :] * gy[None, :, :], 1.0)  # (nx, ny, h)
        return np.log1p(-self.beta * p).sum(axis=2)

    def update(self, position: np.ndarray, detected: bool, wind: np.ndarray) -> None:
        """One Bayes step for the observation at ``position`` (m), then store ``wind`` (m/s) as u_k."""
        if self.pad_history and not self._winds:
            self._winds = [np.asarray(wind, dtype=float).copy() for _ in range(self.history)]
        log_kappa = self.log_no_detection(np.asarray(position, dtype=float))
        if detected:
            # log(1 - kappa), kept finite where kappa = 1 (no release could have reached the robot).
            log_like = np.log(np.maximum(-np.expm1(log_kappa), 1e-300))
        else:
            log_like = log_kappa
        self._add(log_like)
        self._winds.append(np.asarray(wind, dtype=float).copy())
        del self._winds[:-self.history]

    def exclude(self, position: np.ndarray, radius: float) -> None:
        """Rule out the cells whose centre is within ``radius`` (m) of ``position``: the source is not there."""
        d2 = (self.xc[:, None] - position[0]) ** 2 + (self.yc[None, :] - position[1]) ** 2
        mask = d2 < radius * radius
        if mask.all():
            return
        self._add(np.where(mask, LOG_FLOOR, 0.0))

    def _add(self, log_like: np.ndarray) -> None:
        log_b = np.maximum(self.log_b + log_like, LOG_FLOOR)
        top = log_b.max()
        self.log_b = log_b - (top + math.log(np.exp(log_b - top).sum()))


def _neighbour_max(padded: np.ndarray) -> np.ndarray:
    """For every interior cell of ``padded`` (a grid with a ring of -inf around it), the largest of its 8
    neighbours' values, itself excluded."""
    # Max over each 3-cell column (rows y-1, y, y+1) at every x, then over the columns left and right of
    # the cell and the cells just above and below it: 5 array maxima instead of 8.
    column = np.maximum(np.maximum(padded[:, :-2], padded[:, 2:]), padded[:, 1:-1])
    best = np.maximum(column[:-2], column[2:])
    np.maximum(best, padded[1:-1, :-2], out=best)
    return np.maximum(best, padded[1:-1, 2:], out=best)


def value_iteration(reward: np.ndarray, gamma: float, values: np.ndarray | None = None, tol: float = 1e-4,
                    max_iter: int = 500) -> np.ndarray:
    """Values V = reward + gamma * max over the 8 neighbours of V, by fixed-point iteration.

    The operator is a gamma-contraction, so iterating from a warm start (``values``, e.g. the previous
    step's solution) stops once no value moves by more than ``tol`` times the largest reward.
    """
    padded = np.full((reward.shape[0] + 2, reward.shape[1] + 2), -np.inf)
    v = padded[1:-1, 1:-1]
    v[:] = reward / (1.0 - gamma) if values is None else values
    stop = tol * float(reward.max())
    for _ in range(max_iter):
        new = reward + gamma * _neighbour_max(padded)
        change = float(np.abs(new - v).max())
        v[:] = new
        if change <= stop:
            break
    return v.copy()


class BayesianNavigator(Navigator):
    """Zigzag until the first detection, then steer by the posterior of a :class:`SourceMap`.

    Steering is **[reconstructed]** (``baselines.md`` §3). ``planner="value_iteration"`` (the default,
    chosen on validation) is the 2021 restatement's planner: the posterior is the reward of an 8-neighbour
    value iteration with discount ``gamma`` = 0.9 and the robot heads for the centre of the neighbouring
    cell of highest value, so nearby probability mass outweighs an equally probable cell far away.
    ``planner="argmax"`` heads for the centre of the most probable cell. Known failure mode: with few
    detections the robot circles near the best cell, since non-detections there keep moving it.

    :param shape: map cells (nx, ny)
    :param beta: P(detect | filament present)
    :param history: flow-history length (s)
    :param sigma: plume spread per unit time (m/sqrt(s)); None = the cell size
    :param pad_history: see :class:`SourceMap`
    :param planner: ``"argmax"`` or ``"value_iteration"``
    :param gamma: discount per cell move of the value iteration; 0.9 as in the 2021 restatement
    :param exclusion_radius: cells within this distance (m) of the robot are ruled out every step, because
        the episode would have ended had the source been there (the env's 3-m success radius); 0 disables
    :param zigzag: keyword arguments of the find-plume :class:`ZigzagNavigator`
    """

    PLANNERS = ("argmax", "value_iteration")

    def __init__(self, x_range=(0.0, 100.0), y_range=(-50.0, 50.0), shape: tuple[int, int] = (40, 25),
                 beta: float = 0.1, history: int = 100, sigma: tuple[float, float] | None = None,
                 pad_history: bool = False, planner: str = "value_iteration", gamma: float = 0.9,
                 exclusion_radius: float = 3.0, zigzag: dict[str, Any] | None = None) -> None:
        super().__init__(x_range, y_range)
        if planner not in self.PLANNERS:
            raise ValueError(f"planner={planner!r} must be one of {self.PLANNERS}")
        if not 0.0 < gamma < 1.0:
            raise ValueError(f"gamma={gamma!r} must lie in (0, 1)")
        self.map = SourceMap(x_range, y_range, shape, sigma=sigma, beta=beta, history=history,
                             pad_history=pad_history)
        self.planner, self.gamma = planner, float(gamma)
        self.exclusion_radius = float(exclusion_radius)
        self.zigzag = ZigzagNavigator(x_range, y_range, **(zigzag or {}))
        self.detected_once = False
        self._values: np.ndarray | None = None

    def reset(self, info: dict[str, Any]) -> None:
        self.map.reset()
        self.zigzag.reset(info)
        self.detected_once = False
        self._values = None

    def heading(self, info: dict[str, Any]) -> float:
        pos = np.asarray(info["position"], dtype=float)
        self.map.update(pos, bool(info["detected"]), info["wind"])
        if self.exclusion_radius > 0:
            self.map.exclude(pos, self.exclusion_radius)
        self.detected_once = self.detected_once or bool(info["detected"])
        if not self.detected_once:
            return self.zigzag.heading(info)
        target = self.map.most_probable() if self.planner == "argmax" else self._best_neighbour(pos)
        if float(np.hypot(*(target - pos))) < 0.5:
            # On the target's centre: face upwind, toward where the odour comes from.
            return math.atan2(-info["wind"][1], -info["wind"][0])
        return math.atan2(target[1] - pos[1], target[0] - pos[0])

    def _best_neighbour(self, pos: np.ndarray) -> np.ndarray:
        """Centre (m) of the robot's neighbouring cell of highest value under the posterior reward."""
        self._values = value_iteration(self.map.posterior(), self.gamma, self._values)
        nx, ny = self.map.shape
        ix = int(np.clip((pos[0] - self.x_range[0]) // self.map.cell[0], 0, nx - 1))
        iy = int(np.clip((pos[1] - self.y_range[0]) // self.map.cell[1], 0, ny - 1))
        best, target = -np.inf, (ix, iy)
        for jx in range(max(ix - 1, 0), min(ix + 2, nx)):
            for jy in range(max(iy - 1, 0), min(iy + 2, ny)):
                if (jx, jy) != (ix, iy) and self._values[jx, jy] > best:
                    best, target = self._values[jx, jy], (jx, jy)
        return np.array([self.map.xc[target[0]], self.map.yc[target[1]]])
