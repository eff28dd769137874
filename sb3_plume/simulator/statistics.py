"""Plume statistics used to compare simulator settings with the reference numbers of the specification.

Wind-direction spread at a probe point, meander of the plume centre line, and detection rates on the
plume axis: the quantities by which the calibration in ``docs/calibration.md`` is judged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sb3_plume.simulator.config import PlumeConfig
from sb3_plume.simulator.plume import PlumeSimulator


@dataclass
class PlumeStatistics:
    """Statistics of one simulator setting, averaged over ``n_envs`` plumes and ``seconds`` each.

    :param wind_direction_std_deg: std of the wind direction at ``probe`` (degrees)
    :param centre_std: std over time of the mean filament y in the x-band ``band`` (m)
    :param detection_rate: fraction of 1-s samples above ``threshold`` at each downwind distance
    """

    wind_direction_std_deg: float
    centre_std: float
    detection_rate: dict[float, float]
    mean_filaments: float


def measure_plume_statistics(
    config: PlumeConfig, *, seconds: int = 300, n_envs: int = 8, seed: int = 0, threshold: float = 100.0,
    probe: tuple[float, float] = (50.0, 0.0), band: tuple[float, float] = (60.0, 70.0),
    downwind: tuple[float, ...] = (20.0, 40.0, 60.0),
) -> PlumeStatistics:
    """Run ``n_envs`` plumes for ``seconds`` s each and measure their statistics (see the class)."""
    sim = PlumeSimulator(config, n_envs=n_envs)
    sim.reset([np.random.default_rng([seed, e]) for e in range(n_envs)])
    sx, sy = config.source
    points = [(sx + d, sy) for d in downwind]
    directions, centres, counts = [], [], []
    hits = np.zeros(len(points))
    samples = 0
    for _ in range(seconds):
        sim.advance(1.0)
        _, wind = sim.sense(np.tile(probe, (n_envs, 1)))
        directions.append(np.degrees(np.arctan2(wind[:, 1], wind[:, 0])))
        for k, p in enumerate(points):
            conc, _ = sim.sense(np.tile(p, (n_envs, 1)))
            hits[k] += np.count_nonzero(conc > threshold)
        samples += n_envs
        for e in range(n_envs):
            pos, _ = sim.filaments(e)
            inside = (pos[:, 0] >= band[0]) & (pos[:, 0] < band[1])
            centres.append((e, pos[inside, 1].mean() if inside.any() else np.nan))
        counts.append(sim.count.mean())
    dirs = np.asarray(directions)
    per_env = [np.array([c for e2, c in centres if e2 == e]) for e in range(n_envs)]
    centre_std = float(np.nanmean([np.nanstd(c) for c in per_env]))
    return PlumeStatistics(
        wind_direction_std_deg=float(np.mean(dirs.std(axis=0))),
        centre_std=centre_std,
        detection_rate={d: float(h / samples) for d, h in zip(downwind, hits, strict=True)},
        mean_filaments=float(np.mean(counts)),
    )
