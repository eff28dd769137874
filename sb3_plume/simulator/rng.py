"""Per-environment random streams for compiled kernels (xoshiro256** with Box-Muller normals).

Each environment of a batch owns a 4-word xoshiro256** state, seeded from that environment's
``np.random.Generator`` (its ``self.np_random``). A batch kernel can then draw every environment's noise
inside one compiled loop, and an environment's plume does not depend on which batch it runs in.
"""

from __future__ import annotations

import numpy as np
from numba import njit, uint64

_ONE = uint64(1)
_MASK53 = 1.0 / 9007199254740992.0  # 2^-53


@njit(inline="always")
def _rotl(x: np.uint64, k: int) -> np.uint64:
    return (x << uint64(k)) | (x >> uint64(64 - k))


@njit(inline="always")
def next_uniform(state: np.ndarray) -> float:
    """A float in (0, 1] from the xoshiro256** state ``state`` (uint64[4]), advanced in place."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    result = _rotl(s1 * uint64(5), 7) * uint64(9)
    t = s1 << uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    # Top 53 bits; +1 keeps the value away from 0 so that log() below is finite.
    return (float(result >> uint64(11)) + 1.0) * _MASK53


@njit(inline="always")
def next_normal_pair(state: np.ndarray) -> tuple[float, float]:
    """Two independent N(0, 1) draws from ``state`` (Marsaglia's polar method).

    A point uniform in the unit disc gives two exact normals with one log and one sqrt; it avoids
    Box-Muller's cos and sin, which cost twice as much here. Accepts pi/4 of the draws.
    """
    while True:
        u1 = 2.0 * next_uniform(state) - 1.0
        u2 = 2.0 * next_uniform(state) - 1.0
        r2 = u1 * u1 + u2 * u2
        if 0.0 < r2 < 1.0:
            scale = np.sqrt(-2.0 * np.log(r2) / r2)
            return u1 * scale, u2 * scale


def seed_state(rng: np.random.Generator) -> np.ndarray:
    """A fresh xoshiro256** state (uint64[4]) drawn from ``rng``; never all zeros."""
    state = rng.integers(0, np.iinfo(np.uint64).max, size=4, dtype=np.uint64, endpoint=True)
    if not state.any():
        state[0] = _ONE
    return state
