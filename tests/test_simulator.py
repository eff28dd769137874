"""Physics invariants, determinism and input validation of the F02 plume simulator."""

import math

import numpy as np
import pytest

from sb3_plume.simulator import PlumeConfig, PlumeInstabilityError, PlumeSimulator
from sb3_plume.simulator.filaments import filament_kernel
from sb3_plume.simulator.statistics import measure_plume_statistics


def make_sim(n_envs=1, seeds=(0,), **config):
    sim = PlumeSimulator(PlumeConfig(**config), n_envs=n_envs)
    sim.reset([np.random.default_rng(s) for s in seeds])
    return sim


def test_same_seed_same_plume_different_seed_different_plume():
    a, b, c = make_sim(seeds=(1,), zeta=5), make_sim(seeds=(1,), zeta=5), make_sim(seeds=(2,), zeta=5)
    for sim in (a, b, c):
        sim.advance(20.0)
    np.testing.assert_array_equal(a.filaments()[0], b.filaments()[0])
    np.testing.assert_array_equal(a.u, b.u)
    assert a.count[0] != c.count[0] or not np.array_equal(a.filaments()[0], c.filaments()[0])
    assert not np.allclose(a.u, c.u)


def test_env_in_a_batch_matches_env_alone():
    """Each plume has its own random stream: batch membership does not change it."""
    alone = make_sim(seeds=(7,), zeta=4)
    batch = make_sim(n_envs=3, seeds=(5, 7, 9), zeta=4)
    alone.advance(10.0)
    batch.advance(10.0)
    np.testing.assert_array_equal(alone.filaments(0)[0], batch.filaments(1)[0])
    np.testing.assert_array_equal(alone.u[0], batch.u[1])


def test_no_boundary_noise_filaments_drift_at_mean_wind_on_the_source_axis():
    sim = make_sim(zeta=0.0, dispersion=0.0, mean_wind=(1.0, 0.0))
    np.testing.assert_allclose(sim.u, 1.0)
    np.testing.assert_allclose(sim.v, 0.0, atol=1e-12)
    pos, r2 = sim.filaments()
    np.testing.assert_allclose(pos[:, 1], 0.0, atol=1e-12)  # on the axis y = 0 of the source (20, 0)
    # Released every 0.1 s and moving at 1 m/s: consecutive filaments are 0.1 m apart along x.
    np.testing.assert_allclose(np.diff(np.sort(pos[:, 0])), 0.1, atol=1e-9)
    # Ages follow from positions: x - 20 = U0 t and R^2 = R0^2 + gamma t.
    np.testing.assert_allclose(r2, 0.001 + 0.001 * (pos[:, 0] - 20.0), atol=1e-9)


def test_no_boundary_noise_with_dispersion_centre_stays_on_axis():
    sim = make_sim(seeds=(3,), zeta=0.0, dispersion=0.5)
    ys = []
    for _ in range(30):
        sim.advance(1.0)
        pos, _ = sim.filaments()
        band = (pos[:, 0] > 40) & (pos[:, 0] < 80)
        ys.append(pos[band, 1].mean())
    assert abs(np.mean(ys)) < 0.3
    # Spread grows like sigma sqrt(t): at 60 m downwind (t = 60 s) about 0.5 * sqrt(60) = 3.9 m.
    pos, _ = sim.filaments()
    far = (pos[:, 0] > 75) & (pos[:, 0] < 85)
    assert 0.5 * math.sqrt(60) * 0.7 < pos[far, 1].std() < 0.5 * math.sqrt(60) * 1.3


def test_filament_spread_does_not_depend_on_the_time_step():
    spreads = []
    for filament_dt in (0.1, 1.0):
        sim = make_sim(seeds=(11,), zeta=0.0, dispersion=1.0, filament_dt=filament_dt)
        pos, _ = sim.filaments()
        band = (pos[:, 0] > 55) & (pos[:, 0] < 65)  # ~40 s old
        spreads.append(pos[band, 1].std())
    assert spreads[0] == pytest.approx(spreads[1], rel=0.2)
    assert spreads[0] == pytest.approx(math.sqrt(40.0), rel=0.25)


def test_kernel_integrates_to_the_filament_strength():
    r2, q = 0.01, 8.3e8  # R = 0.1 m
    h = 0.01  # m
    axis = np.arange(-0.6, 0.6 + h / 2, h)
    grid = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1)
    conc = filament_kernel(grid, r2, q)  # molecules/cm^3
    total = conc.sum() * (h * 100) ** 3  # cell volume in cm^3
    assert total == pytest.approx(q, rel=1e-3)


@pytest.mark.parametrize("zeta", [0.0, 2.0, 5.0, 6.0])
@pytest.mark.parametrize("mean_wind", [(1.0, 0.0), (0.5, 0.3), (2.0, -0.5)])
def test_concentration_non_negative_and_finite(zeta, mean_wind):
    sim = make_sim(seeds=(4,), zeta=zeta, mean_wind=mean_wind, plume_warmup=30.0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        sim.advance(1.0)
        pts = np.column_stack([rng.uniform(0, 100, 50), rng.uniform(-50, 50, 50)])
        for p in pts:
            conc, wind = sim.sense(p[None, :])
            assert np.isfinite(conc).all() and (conc >= 0).all()
            assert np.isfinite(wind).all()
        assert np.isfinite(sim.u).all() and np.isfinite(sim.v).all()
    assert sim.count[0] > 0


def test_turbulence_beyond_the_stable_range_is_rejected():
    with pytest.raises(ValueError, match=r"dt=0\.1 is outside the accepted range"):
        PlumeConfig(zeta=10.0, mean_wind=(2.0, -0.5))


def test_zeta_5_meanders_more_than_zeta_2():
    calm = measure_plume_statistics(PlumeConfig(zeta=2.0), seconds=150, n_envs=4)
    rough = measure_plume_statistics(PlumeConfig(zeta=5.0), seconds=150, n_envs=4)
    assert rough.wind_direction_std_deg > 2.5 * calm.wind_direction_std_deg
    assert rough.centre_std > 2.5 * calm.centre_std
    # Detections on the axis 40 m downwind drop when the plume meanders.
    assert rough.detection_rate[40.0] < 0.6 * calm.detection_rate[40.0]


def test_stability_guard_rejects_large_time_step():
    with pytest.raises(ValueError, match=r"dt=1\.0 is outside the accepted range \(0\.0, 0\.625"):
        PlumeConfig(dt=1.0, filament_dt=1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"zeta": -1.0}, r"zeta=-1\.0 is outside the accepted range \[0\.0, 10\.0\]"),
        ({"zeta": float("nan")}, "zeta=nan"),
        ({"source": (150.0, 0.0)}, r"source=\(150\.0, 0\.0\) is outside the search area"),
        ({"diffusivity": 0.0}, "diffusivity=0.0"),
        ({"mean_wind": (float("inf"), 0.0)}, "mean_wind"),
        ({"filament_dt": 0.25}, "whole multiple of dt"),
        ({"grid_shape": (2, 21)}, "grid_shape"),
        ({"boundary_noise": "pink"}, "boundary_noise='pink'"),
    ],
)
def test_invalid_settings_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PlumeConfig(**kwargs)


def test_runtime_instability_raises_instead_of_nan():
    sim = make_sim(zeta=2.0, plume_warmup=0.0, wind_spinup=0.0)
    sim.u[0, 10, 10] = np.nan
    with pytest.raises(PlumeInstabilityError, match="exceeds the stable limit"):
        sim.advance(1.0)


def test_configure_validates_and_changes_zeta():
    sim = make_sim(n_envs=2, seeds=(0, 1))
    sim.configure([1], zeta=5.0)
    assert sim.configs[0].zeta == 2.0 and sim.configs[1].zeta == 5.0
    assert sim.gain[1] == pytest.approx(0.2 * 5.0**1.5)
    with pytest.raises(ValueError, match="zeta=-3.0"):
        sim.configure([0], zeta=-3.0)


def test_steady_state_filament_count_matches_travel_time():
    """U0 = 1 m/s and the source 80 m from the downwind wall: ~800 live filaments (10/s for ~80 s)."""
    sim = make_sim(zeta=0.0, dispersion=0.5)
    assert 700 <= sim.count[0] <= 820
