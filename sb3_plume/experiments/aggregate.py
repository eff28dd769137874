"""Results over training seeds: mean ± std and a bootstrap 95 % confidence interval of the mean.

Seeds of one method vary widely in plume tracking, so a table row over seeds reports the spread (std,
``ddof=0`` as the per-trial statistics) and how well the mean itself is known: a percentile bootstrap
over the seeds (resample the seed values with replacement, take the mean of each resample, read the
2.5 and 97.5 percentiles). With a handful of seeds the interval is wide, and it is meant to look so.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

#: Bootstrap resamples: enough that the interval's ends move by well under the last printed digit.
BOOTSTRAP_RESAMPLES = 10_000


@dataclass(frozen=True)
class SeedStatistics:
    """One metric over seeds.

    :param values: the per-seed values, in seed order
    :param mean: their mean
    :param std: their standard deviation (``ddof=0``)
    :param ci_low: lower end of the bootstrap interval of the mean
    :param ci_high: upper end of the bootstrap interval of the mean
    :param confidence: the interval's confidence level
    """

    values: tuple[float, ...]
    mean: float
    std: float
    ci_low: float
    ci_high: float
    confidence: float

    def to_dict(self) -> dict[str, Any]:
        data = asdict(self)
        data["values"] = list(self.values)
        return data


def bootstrap_interval(values: Sequence[float], confidence: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES,
                       seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (seeded, so a table regenerates the same)."""
    data = np.asarray(values, dtype=float)
    if data.ndim != 1 or data.size == 0:
        raise ValueError(f"need a non-empty list of numbers, got {values!r}")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence={confidence!r} must be between 0 and 1")
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, data.size, size=(resamples, data.size))].mean(axis=1)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return float(low), float(high)


def seed_statistics(values: Sequence[float], confidence: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES,
                    seed: int = 0) -> SeedStatistics | None:
    """Mean, std and bootstrap interval of per-seed values; None when there are none."""
    if len(values) == 0:
        return None
    data = np.asarray(values, dtype=float)
    low, high = bootstrap_interval(data, confidence, resamples, seed)
    return SeedStatistics(tuple(float(v) for v in data), float(data.mean()), float(data.std()), low, high, confidence)


def paired_difference(first: Sequence[float], second: Sequence[float], confidence: float = 0.95,
                      resamples: int = BOOTSTRAP_RESAMPLES, seed: int = 0) -> tuple[float, float, float]:
    """Total of ``first - second`` over paired trials (the same trial seeds for both), with a percentile bootstrap
    interval over the trials: (difference, low, high). For successes (0/1) it is the difference in successes; an
    interval that excludes 0 is what a claim that one agent is ahead needs."""
    a, b = np.asarray(first, dtype=float), np.asarray(second, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise ValueError(f"need two equally long non-empty lists of paired trials, got {a.shape} and {b.shape}")
    differences = a - b
    low, high = bootstrap_interval(differences, confidence, resamples, seed)
    return float(differences.sum()), low * differences.size, high * differences.size

