"""``observe_wind_spread``: the observation's extra component, the circular spread of the recent wind direction."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv
from sb3_plume.envs.task import OBSERVATION_KEYWORDS, WIND_SPREAD_SECONDS

KWARGS = {"observe_position": True, "observe_wind_spread": True, "random_source": True, "zigzag_presearch": False}


def expected_spreads(winds: list[np.ndarray]) -> list[float]:
    """The spread after each reading, from the formula: an exponential average of unit vectors from the first."""
    gain = 1.0 - math.exp(-1.0 / WIND_SPREAD_SECONDS)
    mean, out = None, []
    for w in winds:
        unit = w / np.linalg.norm(w)
        mean = unit if mean is None else mean + gain * (unit - mean)
        out.append(min(math.sqrt(-2.0 * math.log(min(np.linalg.norm(mean), 1.0))), math.pi))
    return out


def run(env: PlumeTrackingEnv, seed: int, steps: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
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
    env = PlumeTrackingEnv(zeta=6.0, **KWARGS)
    assert env.observation_space.shape == (8,)
    gym_check_env(env, skip_render_check=True)
    spreads_at_60 = {}
    for zeta in (1.0, 6.0):
        env = PlumeTrackingEnv(zeta=zeta, **KWARGS)
        observations, winds = run(env, seed=4, steps=60)
        assert len(observations) > 30
        np.testing.assert_allclose([o[7] for o in observations], expected_spreads(winds), rtol=1e-4, atol=1e-6)
        assert observations[0][7] == pytest.approx(0.0, abs=1e-6)  # one reading: no spread yet
        assert all(env.observation_space.contains(o) for o in observations)
        spreads_at_60[zeta] = observations[-1][7]
    assert spreads_at_60[6.0] > 3 * spreads_at_60[1.0]  # turbulence swings the wind


def test_the_other_components_are_unchanged_and_a_reset_forgets_the_last_episode():
    plain, _ = run(PlumeTrackingEnv(zeta=5.0, observe_position=True, random_source=True, zigzag_presearch=False), 2, 20)
    env = PlumeTrackingEnv(zeta=5.0, **KWARGS)
    spread, _ = run(env, 2, 20)
    np.testing.assert_array_equal(np.stack(plain), np.stack(spread)[:, :7])
    obs, _ = env.reset(seed=3)
    assert obs[7] == pytest.approx(0.0, abs=1e-6)


def test_batched_env_matches_single_envs_and_the_keyword_travels_with_models():
    venv = PlumeTrackingVecEnv(n_envs=2, zeta=5.0, **KWARGS)
    venv.seed(7)
    obs = venv.reset()
    singles = [PlumeTrackingEnv(zeta=5.0, **KWARGS) for _ in range(2)]
    np.testing.assert_array_equal(obs, np.stack([e.reset(seed=7 + i)[0] for i, e in enumerate(singles)]))
    for _ in range(10):
        obs, _, dones, _ = venv.step(np.array([[0.3], [-0.2]], np.float32))
        if dones.any():
            break
        np.testing.assert_array_equal(obs, np.stack([e.step(np.array([a], np.float32))[0]
                                                     for e, a in zip(singles, (0.3, -0.2), strict=True)]))
    assert "observe_wind_spread" in OBSERVATION_KEYWORDS


@pytest.mark.parametrize("residual", [False, True])
def test_the_navigator_action_stays_last(residual):
    base = {"method": "surge-cast", "kwargs": {}}
    env = PlumeTrackingEnv(zeta=5.0, **KWARGS, **({"residual_to": base} if residual else {}))
    obs, _ = env.reset(seed=1)
    assert obs.shape == ((9,) if residual else (8,))
    assert obs[7] == pytest.approx(0.0, abs=1e-6)
