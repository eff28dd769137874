"""Compiled kernels of the F02 odour filaments (Farrell et al. 2002, sections 1.1 and 2.2-2.4).

A filament is a puff of ``q`` molecules with centre p = (x, y) (m) at the sensor height and squared
radius R^2 (m^2). Filaments are stored compactly in release order: the first ``count`` entries of the
arrays are alive.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from sb3_plume.simulator.rng import next_normal_pair
from sb3_plume.simulator.wind import interpolate

#: (2 pi)^(3/2), the normalisation of a 3-D isotropic Gaussian.
_GAUSS3_NORM = (2.0 * np.pi) ** 1.5
#: molecules/m^3 -> molecules/cm^3
_PER_M3_TO_PER_CM3 = 1e-6
#: Filaments further than this many radii from a point contribute < exp(-40) of their peak.
_CUTOFF_RADII_SQ = 80.0


@njit(cache=True)
def step_filaments(
    fx: np.ndarray, fy: np.ndarray, fr2: np.ndarray, count: int,
    u: np.ndarray, v: np.ndarray, rng_state: np.ndarray,
    x0: float, x1: float, y0: float, y1: float, dx: float, dy: float,
    dispersion: float, growth_rate: float, dt: float,
) -> int:
    """Advance the first ``count`` filaments by ``dt`` (s), drop those that left the area, return the new count.

    Centre:  p <- p + va(p) dt + sigma sqrt(dt) N(0, I)   (va: bilinear wind; the sqrt(dt) makes the
             spread sigma^2 t independent of dt, unlike an implementation that scales by dt)
    Growth:  R^2 <- R^2 + gamma dt
    """
    walk = dispersion * np.sqrt(dt)
    grow = growth_rate * dt
    kept = 0
    for n in range(count):
        x, y = fx[n], fy[n]
        ua, va = interpolate(u, v, x, y, x0, y0, dx, dy)
        nx_, ny_ = next_normal_pair(rng_state)
        x += ua * dt + walk * nx_
        y += va * dt + walk * ny_
        if x0 <= x <= x1 and y0 <= y <= y1:
            fx[kept] = x
            fy[kept] = y
            fr2[kept] = fr2[n] + grow
            kept += 1
    return kept


@njit(cache=True)
def release_filaments(
    fx: np.ndarray, fy: np.ndarray, fr2: np.ndarray, count: int, u: np.ndarray, v: np.ndarray,
    rng_state: np.ndarray, sx: float, sy: float, per_step: int,
    x0: float, y0: float, dx: float, dy: float,
    dispersion: float, growth_rate: float, initial_radius_sq: float, filament_dt: float,
) -> int:
    """Append the ``per_step`` filaments released at (sx, sy) (m) during the last ``filament_dt`` s.

    Releases are evenly spaced in time; filament k (k = 0 .. per_step-1) is ``age = (k + 0.5) dt_f /
    per_step`` s old at the end of the step and is moved by the same equations as
    :func:`step_filaments`, integrated over its age in the wind at the source:
    p = s + va(s) age + sigma sqrt(age) N(0, I),  R^2 = R^2(0) + gamma age.
    """
    ua, va = interpolate(u, v, sx, sy, x0, y0, dx, dy)
    for k in range(per_step):
        age = (per_step - k - 0.5) * filament_dt / per_step
        walk = dispersion * np.sqrt(age)
        n1, n2 = next_normal_pair(rng_state)
        fx[count] = sx + ua * age + walk * n1
        fy[count] = sy + va * age + walk * n2
        fr2[count] = initial_radius_sq + growth_rate * age
        count += 1
    return count


@njit(cache=True, inline="always")
def concentration_at(
    fx: np.ndarray, fy: np.ndarray, fr2: np.ndarray, count: int, q: float, x: float, y: float,
) -> float:
    """Concentration (molecules/cm^3) at (x, y) (m), at the filaments' height.

    C(x) = sum_i q / ((2 pi)^{3/2} R_i^3) exp(-|x - p_i|^2 / (2 R_i^2))     (F02 eqs. 22-23)
    """
    total = 0.0
    for n in range(count):
        ddx = x - fx[n]
        ddy = y - fy[n]
        d2 = ddx * ddx + ddy * ddy
        r2 = fr2[n]
        if d2 < _CUTOFF_RADII_SQ * r2:
            total += q / (_GAUSS3_NORM * r2 * np.sqrt(r2)) * np.exp(-d2 / (2.0 * r2))
    return total * _PER_M3_TO_PER_CM3


def filament_kernel(offsets: np.ndarray, radius_sq: float, q: float) -> np.ndarray:
    """Concentration (molecules/cm^3) of one filament of ``q`` molecules at 3-D ``offsets`` (m) from its centre.

    The same Gaussian as :func:`concentration_at`, in 3-D, exposed so that tests can check that it
    integrates to ``q``.
    """
    d2 = np.sum(np.asarray(offsets, dtype=np.float64) ** 2, axis=-1)
    return q / (_GAUSS3_NORM * radius_sq**1.5) * np.exp(-d2 / (2.0 * radius_sq)) * _PER_M3_TO_PER_CM3
