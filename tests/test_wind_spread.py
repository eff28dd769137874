"""``ObserveWindSpread``: the observation's extra component, the circular spread of the recent wind direction."""

import math

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv
from sb3_plume.envs.wrappers import ObservePosition, ObserveWindSpread, ResidualControl
from sb3_plume.envs.wrappers.wind_spread import WIND_SPREAD_SECONDS

KWARGS = {"episodes": {"random_source": True}, "zigzag_presearch": False}


def spread_env(zeta: float, **kwargs) -> ObserveWindSpread:
    return ObserveWindSpread(ObservePosition(PlumeTrackingEnv(zeta=zeta, **KWARGS, **kwargs)))


def expected_spreads(winds: list[np.ndarray]) -> list[float]:
    """The spread after each reading, from the formula: an exponential average of unit vectors from the first."""
    gain = 1.0 - math.exp(-1.0 / WIND_SPREAD_SECONDS)
    mean, out = None, []
    for w in winds:
        unit = w / np.linalg.norm(w)
        mean = unit if mean is None else mean + gain * (unit - mean)
        out.append(min(math.sqrt(-2.0 * math.log(min(np.linalg.norm(mean), 1.0))), math.pi))
    return out


def run(env, seed: int, steps: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    obs, info = env.reset(seed=seed)
    observations, winds = [obs], [info["wind"]]
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(np.array([0.4], np.float32))
        if terminated or truncated:
            break
        observations.append(obs)
        winds.append(info["wind"])
    return observations, winds


def test_the_spread_follows_the_measured_wind_and_grows_with_turbulence():
    assert spread_env(6.0).observation_space.shape == (8,)
    spreads_at_60 = {}
    for zeta in (1.0, 6.0):
        env = spread_env(zeta)
        observations, winds = run(env, seed=4, steps=60)
        assert len(observations) > 30
        np.testing.assert_allclose([o[7] for o in observations], expected_spreads(winds), rtol=1e-4, atol=1e-6)
        assert observations[0][7] == pytest.approx(0.0, abs=1e-6)  # one reading: no spread yet
        assert all(env.observation_space.contains(o) for o in observations)
        spreads_at_60[zeta] = observations[-1][7]
    assert spreads_at_60[6.0] > 3 * spreads_at_60[1.0]  # turbulence swings the wind


def test_the_other_components_are_unchanged_and_a_reset_forgets_the_last_episode():
    plain, _ = run(ObservePosition(PlumeTrackingEnv(zeta=5.0, **KWARGS)), 2, 20)
    env = spread_env(5.0)
    spread, _ = run(env, 2, 20)
    np.testing.assert_array_equal(np.stack(plain), np.stack(spread)[:, :7])
    obs, _ = env.reset(seed=3)
    assert obs[7] == pytest.approx(0.0, abs=1e-6)


def test_the_average_starts_at_the_hand_over_after_the_presearch():
    """With the pre-search the readings taken during it are not averaged: the first observation has no spread."""
    env = ObserveWindSpread(PlumeTrackingEnv(zeta=6.0))
    obs, info = env.reset(seed=0, options={"start": (80.0, -40.0)})
    assert info["presearch_seconds"] > 10 and obs[5] == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("residual", [False, True])
def test_the_navigator_action_stays_last(residual):
    env = spread_env(5.0)
    if residual:
        env = ResidualControl(env, navigator={"method": "surge-cast", "kwargs": {}})
    obs, _ = env.reset(seed=1)
    assert obs.shape == ((9,) if residual else (8,))
    assert obs[7] == pytest.approx(0.0, abs=1e-6)
