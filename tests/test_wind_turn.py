"""``episodes.wind_turn``: the mean wind turns once during an episode (plumetracknets' switch-once wind)."""

import json

import numpy as np
import pytest

from sb3_plume.cli.main import main
from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv

TURN = {"zigzag_presearch": False, "max_episode_seconds": 200, "episodes": {"wind_turn": (30.0, 90.0)}}


def field_direction(env) -> np.ndarray:
    """The mean of the wind field's interior nodes (m/s)."""
    sim = env.unwrapped.task.sim
    return np.array([sim.u[0, 1:-1, 1:-1].mean(), sim.v[0, 1:-1, 1:-1].mean()])


def direction(wind: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(wind[1], wind[0])))


def test_the_wind_field_points_the_new_way_after_the_turn_and_the_next_episode_starts_unturned():
    env = PlumeTrackingEnv(zeta=2.0, start=(50.0, 0.0), **TURN)
    env.reset(seed=0)
    for _ in range(29):
        env.step(np.zeros(1, dtype=np.float32))
    np.testing.assert_allclose(env.task.sim.mean_wind[0], [1.0, 0.0])
    assert abs(direction(field_direction(env))) < 30.0
    env.step(np.zeros(1, dtype=np.float32))  # the robot's clock reaches 30 s
    np.testing.assert_allclose(env.task.sim.mean_wind[0], [0.0, 1.0], atol=1e-12)
    for _ in range(60):
        _, _, terminated, truncated, info = env.step(np.array([1.0], dtype=np.float32))  # circling near the centre
        assert not (terminated or truncated)
    # Within the corner noise's swing (0.4 m/s per corner at zeta 2) of the new direction, 90 deg.
    assert abs(direction(field_direction(env)) - 90.0) < 30.0, field_direction(env)
    assert info["wind"][1] > 0.5  # the anemometer reads the turned wind
    np.testing.assert_allclose(env.task.sim.mean_wind[0], [0.0, 1.0], atol=1e-12)  # it turned once
    # The next episode starts in the configured wind, as an episode of an env without the turn.
    obs, _ = env.reset(seed=1)
    np.testing.assert_allclose(env.task.sim.mean_wind[0], [1.0, 0.0])
    steady, _ = PlumeTrackingEnv(zeta=2.0, start=(50.0, 0.0), zigzag_presearch=False, max_episode_seconds=200
                                 ).reset(seed=1)
    np.testing.assert_array_equal(obs, steady)


def test_the_batched_env_turns_the_wind_as_the_single_env():
    venv = PlumeTrackingVecEnv(2, zeta=2.0, **TURN)
    venv.seed(5)
    singles = [PlumeTrackingEnv(zeta=2.0, **TURN) for _ in range(2)]
    obs = venv.reset()
    np.testing.assert_array_equal(obs, np.stack([env.reset(seed=5 + i)[0] for i, env in enumerate(singles)]))
    circling = np.ones((2, 1), dtype=np.float32)  # stays in the area, so both episodes run past the turn
    for _ in range(45):
        obs, _, dones, _ = venv.step(circling)
        assert not dones.any()
        np.testing.assert_array_equal(obs, np.stack([env.step(circling[i])[0] for i, env in enumerate(singles)]))
    np.testing.assert_allclose(venv.task.sim.mean_wind, [[0.0, 1.0], [0.0, 1.0]], atol=1e-12)


def test_bad_wind_turns_are_clear_errors(tmp_path, capsys):
    with pytest.raises(ValueError, match="wind_turn=\\(0.0, 90.0\\) must be None or \\(seconds, degrees\\)"):
        PlumeTrackingEnv(episodes={"wind_turn": (0.0, 90.0)})
    with pytest.raises(ValueError, match="-180 <= degrees <= 180"):
        PlumeTrackingEnv(episodes={"wind_turn": (60.0, 270.0)})
    assert main(["evaluate", "--method", "zigzag", "--wind-turn", "60", "200", "--episodes", "1"]) == 2
    assert "--wind-turn 60 200: wind_turn=(60.0, 200.0)" in capsys.readouterr().err


def test_the_evaluation_turns_the_wind_of_every_trial(tmp_path):
    out = tmp_path / "turn.json"
    assert main(["evaluate", "--method", "surge-cast", "--zeta", "2", "--wind-turn", "60", "90", "--episodes", "2",
                 "--workers", "1", "--no-progress", "--json", str(out)]) == 0
    turned = json.loads(out.read_text())
    assert main(["evaluate", "--method", "surge-cast", "--zeta", "2", "--episodes", "2", "--workers", "1",
                 "--no-progress", "--json", str(out)]) == 0
    steady = json.loads(out.read_text())
    assert (turned["wind_turn"], steady["wind_turn"]) == ([60.0, 90.0], None)  # each result records its wind
    # The same trials until the turn, apart after it.
    for a, b in zip(turned["trials"], steady["trials"], strict=True):
        assert a["trajectory"][:61] == b["trajectory"][:61]
        assert a["trajectory"][61:] != b["trajectory"][61:]
