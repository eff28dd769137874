"""The square area's quarter turns are symmetries of the simulated physics, and of a navigator that steers by the
measured wind.

Turning the mean wind, the source and the start by 90, 180 or 270 deg about the area's centre gives the same plume in
distribution (the F02 equations are isotropic, the 21 x 21 grid has equal spacing along x and y, and the eight
corner-noise processes are independent and identically distributed), though not the same realisation: the random
numbers go to the corners and the filaments' two components in a fixed order. So the tests compare statistics, each
within a stated multiple of its standard error.
"""

import math

import numpy as np
import pytest

from sb3_plume.experiments.evaluation import TABLE_MEAN_WIND, TABLE_SOURCE, TABLE_START, EvaluationConfig, evaluate
from sb3_plume.experiments.policies import PolicySpec
from sb3_plume.simulator import PlumeConfig
from tests.rotation import rotate_point, rotate_vector

#: Probe points as offsets (m) from the source in the wind's frame (downwind, to the left of the wind): on the
#: centre line near and far, off it on both sides, and one upwind of the source, where the odour never is.
PROBE_OFFSETS = ((10.0, 0.0), (25.0, 0.0), (45.0, 0.0), (25.0, 6.0), (25.0, -12.0), (-10.0, 0.0))
#: Detection threshold (molecules/cm^3) of the env's sensor.
THRESHOLD = 100.0
#: A statistic of a turned area agrees with the unturned one when their difference is within this many standard
#: errors of the difference (four: 18 comparisons per test stay clear of a chance failure, p ~ 1e-3 together).
TOLERANCE_SE = 4.0


def detection_fractions(zeta: float, replicas: int, seconds: int) -> np.ndarray:
    """(4, replicas, probes): the fraction of ``seconds`` one-second samples above threshold at each probe of each
    independent plume, for the Table's source and wind turned by 0, 1, 2 and 3 quarter turns."""
    from sb3_plume.simulator.plume import PlumeSimulator

    config = PlumeConfig(zeta=zeta, source=TABLE_SOURCE, mean_wind=TABLE_MEAN_WIND)
    sim = PlumeSimulator(config, n_envs=4 * replicas)
    probes = np.empty((4 * replicas, len(PROBE_OFFSETS), 2))
    for turns in range(4):
        ids = list(range(turns * replicas, (turns + 1) * replicas))
        source = rotate_point(TABLE_SOURCE, turns)
        sim.configure(ids, mean_wind=rotate_vector(TABLE_MEAN_WIND, turns), source=source)
        for k, offset in enumerate(PROBE_OFFSETS):
            probes[ids, k] = np.add(source, rotate_vector(offset, turns))
    sim.reset([np.random.default_rng([7, e]) for e in range(sim.n_envs)])
    hits = np.zeros((sim.n_envs, len(PROBE_OFFSETS)))
    for _ in range(seconds):
        sim.advance(1.0)
        for k in range(len(PROBE_OFFSETS)):
            concentration, _ = sim.sense(probes[:, k])
            hits[:, k] += concentration > THRESHOLD
    return (hits / seconds).reshape(4, replicas, len(PROBE_OFFSETS))


def assert_turned_statistics_agree(fractions: np.ndarray) -> None:
    """Each turned area's mean detection fraction at each probe within :data:`TOLERANCE_SE` standard errors (over the
    independent plumes) of the unturned one's, plus 0.01 for probes whose samples hardly vary."""
    mean = fractions.mean(axis=1)
    se = fractions.std(axis=1, ddof=1) / math.sqrt(fractions.shape[1])
    for turns in (1, 2, 3):
        limit = TOLERANCE_SE * np.hypot(se[turns], se[0]) + 0.01
        assert np.all(np.abs(mean[turns] - mean[0]) <= limit), (turns, mean[turns], mean[0], limit)


def _check_detection_symmetry(zeta: float, replicas: int, seconds: int) -> None:
    fractions = detection_fractions(zeta, replicas, seconds)
    assert_turned_statistics_agree(fractions)
    mean = fractions.mean(axis=(0, 1))
    # The probes tell places apart (odour downwind, none upwind), so a turn that got the plume's direction wrong
    # would fail above.
    assert mean[0] > 0.1 and mean[-1] == 0.0, mean
    shuffled = fractions[:, :, [1, 5, 0, 2, 3, 4]]  # the same plumes read at the wrong probes
    with pytest.raises(AssertionError):
        assert_turned_statistics_agree(np.concatenate([fractions[:1], shuffled[1:]]))


def test_detection_statistics_turn_with_the_area():
    _check_detection_symmetry(zeta=5.0, replicas=16, seconds=200)


@pytest.mark.slow
@pytest.mark.parametrize("zeta", [2.0, 5.0])
def test_detection_statistics_turn_with_the_area_long(zeta):
    _check_detection_symmetry(zeta=zeta, replicas=32, seconds=300)


def surge_cast_on_turned_table(zeta: float, episodes: int) -> list:
    """Surge-cast's results on the Table trials (start, source and wind turned by 0-3 quarter turns), seed 1."""
    results = []
    for turns in range(4):
        config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=1, workers=1, progress=False,
                                  keep_trajectories=False, start=rotate_point(TABLE_START, turns),
                                  source=rotate_point(TABLE_SOURCE, turns),
                                  mean_wind=rotate_vector(TABLE_MEAN_WIND, turns))
        results.append(evaluate(PolicySpec("surge-cast"), config))
    return results


def _check_surge_cast_symmetry(zeta: float, episodes: int) -> None:
    """Successes agree within binomial noise, :data:`TOLERANCE_SE` standard errors of the difference of two
    proportions at the pooled rate (plus one trial), and so do the mean search times."""
    results = surge_cast_on_turned_table(zeta, episodes)
    pooled = sum(r.successes for r in results) / (4 * episodes)
    assert pooled > 0.5, pooled  # the navigator works on the Table: a turn that broke it would show
    binomial_limit = TOLERANCE_SE * math.sqrt(2 * pooled * (1 - pooled) / episodes) + 1 / episodes
    times = [np.array([t.search_time for t in r.trials if t.success]) for r in results]
    for turns in (1, 2, 3):
        assert abs(results[turns].success_rate - results[0].success_rate) <= binomial_limit, (
            turns, [r.successes for r in results], binomial_limit)
        se = math.hypot(times[turns].std(ddof=1) / math.sqrt(times[turns].size),
                        times[0].std(ddof=1) / math.sqrt(times[0].size))
        assert abs(times[turns].mean() - times[0].mean()) <= TOLERANCE_SE * se, (
            turns, [t.mean() for t in times], se)


def test_surge_cast_on_the_table_turns_with_the_area():
    _check_surge_cast_symmetry(zeta=5.0, episodes=40)


@pytest.mark.slow
@pytest.mark.parametrize("zeta", [2.0, 5.0])
def test_surge_cast_on_the_table_turns_with_the_area_long(zeta):
    _check_surge_cast_symmetry(zeta=zeta, episodes=100)
