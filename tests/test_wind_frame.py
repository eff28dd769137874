"""WindFrameObservation: the observation in the measured mean wind's frame turns with the episode."""

import math

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv
from sb3_plume.envs.wrappers import ObservePosition, WindFrameObservation
from sb3_plume.envs.wrappers.wind_frame import MEAN_WIND_SECONDS, ray_distances
from tests.rotation import rotate_point, rotate_vector


def episode_infos(seed: int, steps: int) -> list[dict]:
    """The infos of one seeded episode at zeta 5 with a random source and random turns (no pre-search, so the wind
    swings under the robot from its start)."""
    env = PlumeTrackingEnv(zeta=5.0, mean_wind=(math.cos(0.4), math.sin(0.4)), zigzag_presearch=False,
                           max_episode_seconds=steps + 1, episodes={"random_source": True, "start_margin": 20.0})
    _, info = env.reset(seed=seed)
    infos = [info]
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(rng.uniform(-0.3, 0.3, 1).astype(np.float32))
        infos.append(info)
        if terminated or truncated:
            break
    return infos


def turned(info: dict, turns: int) -> dict:
    """``info`` of the same moment in the episode turned about the area's centre by ``turns`` quarter turns."""
    return {**info, "position": np.array(rotate_point(info["position"], turns)),
            "wind": np.array(rotate_vector(info["wind"], turns)), "heading": info["heading"] + turns * math.pi / 2}


def observations(infos: list[dict]) -> np.ndarray:
    """The wrapper's observations of an episode given by its infos (delta from eq. 2's rule)."""
    wrapper = WindFrameObservation(PlumeTrackingEnv())
    rows = []
    for k, info in enumerate(infos):
        delta = np.array([[0, 0, 0, 0, min(info["time_since_detection"], 100.0) / 100.0]], dtype=np.float32)
        rows.append(wrapper.apply(delta, wrapper.features([info], np.array([0]), start=k == 0))[0])
    return np.array(rows)


@pytest.mark.parametrize("turns", [1, 2, 3])
def test_the_observation_is_the_same_when_the_whole_episode_is_turned(turns):
    infos = episode_infos(seed=3, steps=120)
    assert len(infos) > 60
    reference = observations(infos)
    np.testing.assert_allclose(observations([turned(i, turns) for i in infos]), reference, atol=1e-5)
    # eq. 2 itself is not invariant: the test would see a frame that did not turn.
    compass = np.array([np.r_[i["wind"], i["heading"]] for i in infos])
    assert np.abs(np.array([np.r_[t["wind"], t["heading"]] for t in (turned(i, turns) for i in infos)])
                  - compass).max() > 0.5
    # The observation moves within the episode: the frame, the wind and the rays all change.
    assert np.all(np.ptp(reference[:, [0, 1, 2, 3, 5, 6, 7, 8]], axis=0) > 0.05)


def test_the_mean_wind_follows_the_anemometer_with_its_time_constant():
    """A wind that turns by 90 deg: after one time constant the frame has turned by the angle of a running average
    that kept e^-1 of the old direction."""
    wrapper = WindFrameObservation(PlumeTrackingEnv())
    info = {"position": np.array([50.0, 0.0]), "heading": 0.0, "wind": np.array([1.0, 0.0])}
    wrapper.features([info], np.array([0]), start=True)
    for _ in range(int(MEAN_WIND_SECONDS)):
        features = wrapper.features([{**info, "wind": np.array([0.0, 1.0])}], np.array([0]), start=False)
    kept = math.exp(-1.0)
    theta = math.atan2(1.0 - kept, kept)
    # Heading 0 seen from a frame turned by theta: velocity (cos -theta, sin -theta).
    np.testing.assert_allclose(features[0, :2], [math.cos(theta), -math.sin(theta)], atol=1e-9)


def test_rays_measure_the_walls_ahead_left_behind_and_right():
    distances = ray_distances(np.array([[30.0, 10.0], [130.0, 0.0]]), np.array([0.0, 0.0]), (0.0, 100.0),
                              (-50.0, 50.0))
    np.testing.assert_allclose(distances[0], [70.0, 40.0, 30.0, 60.0])
    np.testing.assert_allclose(distances[1], [0.0, 0.0, 0.0, 0.0])  # outside the area
    oblique = ray_distances(np.array([[50.0, 0.0]]), np.array([math.pi / 4]), (0.0, 100.0), (-50.0, 50.0))
    np.testing.assert_allclose(oblique[0], [50.0 * math.sqrt(2)] * 4)


def test_it_wraps_eq2_only_and_its_space_holds_its_observations():
    with pytest.raises(ValueError, match="shape \\(5,\\)"):
        WindFrameObservation(ObservePosition(PlumeTrackingEnv()))
    env = WindFrameObservation(PlumeTrackingEnv(zeta=5.0, max_episode_seconds=60))
    obs, _ = env.reset(seed=0)
    assert obs.shape == (11,) and env.observation_space.contains(obs)
    for _ in range(30):
        obs, *_ = env.step(np.array([0.3], dtype=np.float32))
        assert env.observation_space.contains(obs)
