"""Compiled kernels of the F02 wind field (Farrell et al. 2002, section 2.1) for one environment.

The wind is a 2-D velocity (u, v) in m/s on a regular grid of nodes ``u[j, i]`` at
x_i = x0 + i dx, y_j = y0 + j dy (m). The outer ring of nodes holds the boundary condition; the
interior follows an advection-diffusion equation stepped with explicit Euler and centred differences.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_plume.simulator.rng import next_normal_pair

# Corner order used everywhere: 0 = (x0, y0), 1 = (x1, y0), 2 = (x1, y1), 3 = (x0, y1).


@njit(cache=True)
def step_corner_noise(
    noise: np.ndarray, corners: np.ndarray, rng_state: np.ndarray, mean_wind: np.ndarray,
    coloured: bool, gain: float, a: float, b: float, white_std: float, dt: float,
) -> None:
    """Advance the 8 boundary-corner noise processes by ``dt`` (s) and write corner velocities.

    :param noise: (4, 2, 2) filter states [corner, component (u, v), (x0, x1)]; x0 in m/s, x1 in m/s^2
    :param corners: (4, 2) output corner velocities (m/s)
    :param coloured: F02's filter H(s) = G a / (s^2 + b s + a) on unit white noise, in SDE form
        (Euler-Maruyama, so the amplitude does not depend on dt); otherwise white noise of std ``white_std``
    """
    sqrt_dt = np.sqrt(dt)
    for k in range(4):
        n_u, n_v = next_normal_pair(rng_state)
        for c in range(2):
            n = n_u if c == 0 else n_v
            if coloured:
                # x0' = x1 ;  x1' = -a x0 - b x1 + G a n(t)
                noise[k, c, 0] += dt * noise[k, c, 1]
                noise[k, c, 1] += dt * (-a * noise[k, c, 0] - b * noise[k, c, 1]) + gain * a * sqrt_dt * n
                corners[k, c] = mean_wind[c] + noise[k, c, 0]
            else:
                corners[k, c] = mean_wind[c] + white_std * n


@njit(cache=True)
def apply_boundary(u: np.ndarray, v: np.ndarray, corners: np.ndarray) -> None:
    """Set the boundary ring of (u, v) by linear interpolation along each edge between its corners."""
    ny, nx = u.shape
    for i in range(nx):
        s = i / (nx - 1)
        # bottom edge: corner 0 -> 1; top edge: corner 3 -> 2
        u[0, i] = corners[0, 0] + s * (corners[1, 0] - corners[0, 0])
        v[0, i] = corners[0, 1] + s * (corners[1, 1] - corners[0, 1])
        u[ny - 1, i] = corners[3, 0] + s * (corners[2, 0] - corners[3, 0])
        v[ny - 1, i] = corners[3, 1] + s * (corners[2, 1] - corners[3, 1])
    for j in range(1, ny - 1):
        s = j / (ny - 1)
        # left edge: corner 0 -> 3; right edge: corner 1 -> 2
        u[j, 0] = corners[0, 0] + s * (corners[3, 0] - corners[0, 0])
        v[j, 0] = corners[0, 1] + s * (corners[3, 1] - corners[0, 1])
        u[j, nx - 1] = corners[1, 0] + s * (corners[2, 0] - corners[1, 0])
        v[j, nx - 1] = corners[1, 1] + s * (corners[2, 1] - corners[1, 1])


@njit(cache=True)
def step_interior(
    u: np.ndarray, v: np.ndarray, u_new: np.ndarray, v_new: np.ndarray,
    dx: float, dy: float, diffusivity: float, dt: float,
) -> float:
    """One explicit Euler step of the interior nodes; returns the largest speed (m/s) afterwards.

    du/dt = -u du/dx - v du/dy + K/2 (d2u/dx2 + d2u/dy2)
    dv/dt = -u dv/dx - v dv/dy + K/2 (d2v/dx2 + d2v/dy2)
    Stable for dt <= min(dx, dy)^2 / (2K) (diffusion) and dt <= min(dx, dy) / |u| (CFL).
    """
    ny, nx = u.shape
    half_k = 0.5 * diffusivity
    cx, cy = 1.0 / (2.0 * dx), 1.0 / (2.0 * dy)
    kx, ky = half_k / (dx * dx), half_k / (dy * dy)
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            uc, vc = u[j, i], v[j, i]
            du_dx = (u[j, i + 1] - u[j, i - 1]) * cx
            du_dy = (u[j + 1, i] - u[j - 1, i]) * cy
            dv_dx = (v[j, i + 1] - v[j, i - 1]) * cx
            dv_dy = (v[j + 1, i] - v[j - 1, i]) * cy
            lap_u = (u[j, i + 1] - 2.0 * uc + u[j, i - 1]) * kx + (u[j + 1, i] - 2.0 * uc + u[j - 1, i]) * ky
            lap_v = (v[j, i + 1] - 2.0 * vc + v[j, i - 1]) * kx + (v[j + 1, i] - 2.0 * vc + v[j - 1, i]) * ky
            u_new[j, i] = uc + dt * (-uc * du_dx - vc * du_dy + lap_u)
            v_new[j, i] = vc + dt * (-uc * dv_dx - vc * dv_dy + lap_v)
    speed_max = 0.0
    total = 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            u[j, i] = u_new[j, i]
            v[j, i] = v_new[j, i]
            s = abs(u[j, i]) + abs(v[j, i])
            total += s
            if s > speed_max:
                speed_max = s
    # A NaN or inf anywhere makes the sum non-finite: report it as an infinite speed to the caller's check.
    return speed_max if np.isfinite(total) else np.inf


@njit(cache=True, inline="always")
def interpolate(
    u: np.ndarray, v: np.ndarray, x: float, y: float, x0: float, y0: float, dx: float, dy: float,
) -> tuple[float, float]:
    """Bilinear interpolation of (u, v) (m/s) at the point (x, y) (m); points outside are clamped."""
    ny, nx = u.shape
    fx = (x - x0) / dx
    fy = (y - y0) / dy
    i = min(max(int(np.floor(fx)), 0), nx - 2)
    j = min(max(int(np.floor(fy)), 0), ny - 2)
    tx = min(max(fx - i, 0.0), 1.0)
    ty = min(max(fy - j, 0.0), 1.0)
    w00 = (1.0 - tx) * (1.0 - ty)
    w10 = tx * (1.0 - ty)
    w01 = (1.0 - tx) * ty
    w11 = tx * ty
    uu = w00 * u[j, i] + w10 * u[j, i + 1] + w01 * u[j + 1, i] + w11 * u[j + 1, i + 1]
    vv = w00 * v[j, i] + w10 * v[j, i + 1] + w01 * v[j + 1, i] + w11 * v[j + 1, i + 1]
    return uu, vv
