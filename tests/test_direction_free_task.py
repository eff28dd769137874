"""The task with the mean wind from any direction: the zigzag pre-search, downwind starts and random sources follow
the episode's wind, not the +x axis of the paper's Table."""

import math

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv
from sb3_plume.envs.config import DOWNWIND_START_HALF_ANGLE
from sb3_plume.experiments.evaluation import TABLE_SOURCE, TABLE_START
from sb3_plume.navigators.zigzag import ZigzagNavigator
from tests.rotation import rotate_point, rotate_vector

CENTRE = np.array([50.0, 0.0])


def zigzag_path(start: tuple[float, float], wind: tuple[float, float], steps: int) -> np.ndarray:
    """Positions (m) of a robot that follows the zigzag's headings at 1 m/s in a steady, uniform ``wind``."""
    navigator = ZigzagNavigator()
    info = {"position": np.array(start), "wind": np.array(wind), "heading": 0.0}
    navigator.reset(info)
    path = [np.array(start)]
    for _ in range(steps):
        psi = navigator.heading(info)
        info = {**info, "position": info["position"] + [math.cos(psi), math.sin(psi)], "heading": psi}
        path.append(info["position"])
    return np.array(path)


@pytest.mark.parametrize("turns", [1, 2, 3])
def test_the_zigzag_is_the_same_path_turned_with_the_wind(turns):
    """From the Table start, 400 s of legs and wall bounces: with the wind from -y, -x or +y the path is the +x path
    turned about the area's centre."""
    reference = zigzag_path(TABLE_START, (1.0, 0.0), 400)
    turned = zigzag_path(rotate_point(TABLE_START, turns), rotate_vector((1.0, 0.0), turns), 400)
    expected = np.array([rotate_point(p, turns) for p in reference])
    np.testing.assert_allclose(turned, expected, atol=1e-6)
    assert np.ptp(reference[:, 1]) > 60.0  # the path crossed the area and bounced, so the walls were exercised


@pytest.mark.parametrize("wind", [(-1.0, 0.0), (0.0, -1.0), (math.sqrt(0.5), -math.sqrt(0.5))])
def test_the_presearch_zigzags_across_the_measured_wind(wind):
    """Inside the env, each pre-search leg runs 70 deg off the axis of the wind measured at the robot, whatever the
    mean wind's direction, and finds the plume from the Table's start turned to suit."""
    turns = {(-1.0, 0.0): 2, (0.0, -1.0): 3}.get(wind)
    start, source = ((rotate_point(TABLE_START, turns), rotate_point(TABLE_SOURCE, turns)) if turns is not None
                     else ((50.0, 40.0), (25.0, -25.0)))
    env = PlumeTrackingEnv(zeta=2.0, mean_wind=wind, source=source, start=start, max_episode_seconds=400)
    legs = []
    original = env.task._move

    def record(ids, heading):
        measured = env.task.measured_wind[ids[0]]
        off_wind = float(np.angle(np.exp(1j * (heading[0] - math.atan2(measured[1], measured[0])))))
        legs.append(abs(abs(off_wind) - math.pi / 2))  # 0: crosswind, pi/2: along the wind
        original(ids, heading)

    env.task._move = record
    for seed in range(3):
        legs.clear()
        _, info = env.reset(seed=seed)
        assert info["detected"] and len(legs) >= 10, (wind, seed, info["time"], len(legs))
        # 70 deg off the wind's axis is 20 deg off crosswind (a turn away from a wall may pick the other side).
        np.testing.assert_allclose(legs, math.radians(20.0), atol=1e-9)


def test_downwind_starts_and_random_sources_follow_a_wind_from_any_direction():
    episodes = {"downwind_start_probability": 1.0, "wind_angle_range": (-180, 180), "random_source": True}
    env = PlumeTrackingEnv(zeta=2.0, episodes=episodes, zigzag_presearch=False)
    directions, along_source = [], []
    for seed in range(60):
        _, info = env.reset(seed=seed)
        wind = env.task.sim.mean_wind[0]
        unit = wind / np.linalg.norm(wind)
        offset = info["position"] - info["source"]
        assert math.acos(np.clip(offset @ unit / np.linalg.norm(offset), -1, 1)) <= DOWNWIND_START_HALF_ANGLE + 1e-9
        assert np.linalg.norm(wind) == pytest.approx(1.0)
        directions.append(math.atan2(wind[1], wind[0]))
        along_source.append((info["source"] - CENTRE) @ unit)
    # The wind came from every quarter, and the sources drawn with their starts lie upwind of the centre on average
    # (room for a start downwind), in the episode's wind frame.
    assert len(set(np.floor(np.array(directions) / (math.pi / 2)).astype(int))) == 4
    assert np.mean(along_source) < -5.0
