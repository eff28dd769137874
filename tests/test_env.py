"""The PlumeTracking-v0 env: API checks, determinism, rewards and episode ends, rendering, batching."""

import math
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_plume  # noqa: F401  (registers the env)
from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv
from sb3_plume.envs.config import REWARD_FAILURE, REWARD_FOUND, EpisodeDistribution
from sb3_plume.navigators import heading_to_action

ENV_ID = "sb3_plume/PlumeTracking-v0"


def test_gymnasium_and_sb3_check_env_pass_without_warnings():
    env = gym.make(ENV_ID, zeta=5.0).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(env)
        sb3_check_env(env)
    assert [str(w.message) for w in caught] == []


def test_spaces_match_the_paper():
    env = gym.make(ENV_ID)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    assert env.observation_space.shape == (5,)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    # (vx, vy) is the unit-speed heading vector; (ux, uy) the measured wind; delta = 0 at the first detection.
    assert obs[0] == pytest.approx(math.cos(info["heading"]), abs=1e-6)
    assert obs[1] == pytest.approx(math.sin(info["heading"]), abs=1e-6)
    np.testing.assert_allclose(obs[2:4], info["wind"], atol=1e-6)
    assert info["detected"] and obs[4] == 0.0


def rollout(seed, steps=60, **kwargs):
    env = PlumeTrackingEnv(zeta=5.0, **kwargs)
    obs, info = env.reset(seed=seed)
    trace = [obs]
    for k in range(steps):
        obs, reward, terminated, truncated, info = env.step(np.array([0.4 * math.sin(0.3 * k)], np.float32))
        trace.append(obs)
        if terminated or truncated:
            break
    return np.array(trace), info, env


def test_same_seed_same_trajectory_different_seed_different():
    a, info_a, env_a = rollout(3)
    b, info_b, _ = rollout(3)
    c, _, env_c = rollout(4)
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(info_a["position"], info_b["position"])
    assert not np.array_equal(env_a.task.sim.filaments()[0][:50], env_c.task.sim.filaments()[0][:50])


def test_positive_action_turns_clockwise():
    env = PlumeTrackingEnv(zigzag_presearch=False, start=(50.0, 0.0))
    env.reset(seed=0, options={"heading": 0.0})
    _, _, _, _, info = env.step(np.array([1.0], np.float32))
    assert info["heading"] == pytest.approx(-math.pi / 2)
    np.testing.assert_allclose(info["position"], [50.0, -1.0], atol=1e-9)


def test_zigzag_presearch_runs_until_the_first_detection():
    env = PlumeTrackingEnv(zeta=2.0, start=(80.0, -40.0), max_episode_seconds=400)
    _, info = env.reset(seed=1)
    assert info["detected"]
    assert info["presearch_seconds"] == info["time"] > 0
    assert info["time_since_detection"] == 0.0
    env_no = PlumeTrackingEnv(zeta=2.0, start=(80.0, -40.0), zigzag_presearch=False)
    obs, info = env_no.reset(seed=1)
    assert info["time"] == 0.0 and obs[4] == 1.0  # never detected yet: delta at its maximum


def drive_toward(env, target, steps):
    info = env.task.info(0)
    for _ in range(steps):
        heading = math.atan2(target[1] - info["position"][1], target[0] - info["position"][0])
        obs, reward, terminated, truncated, info = env.step(heading_to_action(heading, info["heading"]))
        if terminated or truncated:
            return reward, terminated, truncated, info
    return reward, terminated, truncated, info


def test_finding_the_source_terminates_with_plus_100():
    env = PlumeTrackingEnv(zigzag_presearch=False, start=(30.0, 0.0))
    env.reset(seed=0, options={"heading": math.pi})
    reward, terminated, truncated, info = drive_toward(env, (20.0, 0.0), 20)
    assert (reward, terminated, truncated, info["is_success"]) == (REWARD_FOUND, True, False, True)
    assert info["distance_to_source"] < 3.0


def test_leaving_the_area_terminates_with_minus_100():
    env = PlumeTrackingEnv(zigzag_presearch=False, start=(50.0, 47.5))
    env.reset(seed=0, options={"heading": math.pi / 2})
    reward, terminated, truncated, info = drive_toward(env, (50.0, 80.0), 10)
    assert (reward, terminated, truncated, info["is_success"]) == (REWARD_FAILURE, True, False, False)
    assert info["position"][1] > 50.0


@pytest.mark.parametrize("timeout_is_terminal", [True, False])
def test_time_limit_in_both_modes(timeout_is_terminal):
    env = PlumeTrackingEnv(zigzag_presearch=False, start=(80.0, 30.0), max_episode_seconds=12,
                           timeout_is_terminal=timeout_is_terminal)
    env.reset(seed=0, options={"heading": 0.0})
    for k in range(12):
        # Circle in place: turning 90 degrees every step stays inside the area.
        _, reward, terminated, truncated, info = env.step(np.array([1.0], np.float32))
        if k < 11:
            assert not (terminated or truncated)
    assert info["time"] == 12.0 and not info["is_success"] and not info["detected"]
    assert (terminated, truncated) == ((True, False) if timeout_is_terminal else (False, True))
    # A terminal timeout is the paper's -100 failure; a truncation bootstraps, so it must not also cost -100 (a
    # learner would be charged the failure and the value of the states after it).
    assert reward == (REWARD_FAILURE if timeout_is_terminal else 0.0)


def test_detection_reward_is_one():
    env = PlumeTrackingEnv(zeta=0.5, start=(60.0, 0.0), zigzag_presearch=False)
    env.reset(seed=2, options={"heading": math.pi})
    rewards, detections = [], []
    for _ in range(20):  # straight upwind along the plume axis
        _, reward, terminated, _, info = env.step(np.zeros(1, np.float32))
        rewards.append(reward)
        detections.append(info["detected"])
    assert sum(detections) >= 5
    assert rewards == [1.0 if d else 0.0 for d in detections]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"zeta": -1.0}, "zeta=-1.0"),
        ({"source": (20.0, 80.0)}, "source=(20.0, 80.0) is outside the search area"),
        ({"start": (120.0, 0.0)}, "start=(120.0, 0.0) is outside the search area"),
        ({"max_episode_seconds": 0}, "max_episode_seconds=0.0"),
        ({"threshold": float("nan")}, "threshold=nan"),
        ({"render_mode": "ascii"}, "render_mode='ascii'"),
    ],
)
def test_bad_constructor_arguments_raise_clear_errors(kwargs, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        PlumeTrackingEnv(**kwargs)


def test_bad_reset_options_and_actions_raise_clear_errors():
    env = PlumeTrackingEnv()
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"goal": (1, 2)})
    with pytest.raises(ValueError, match="outside the search area"):
        env.reset(options={"start": (0.0, -70.0)})
    env.reset(seed=0)
    with pytest.raises(ValueError, match="must be finite"):
        env.step(np.array([np.nan], np.float32))


def test_reset_options_override_source_and_start():
    env = PlumeTrackingEnv(zigzag_presearch=False)
    _, info = env.reset(seed=0, options={"start": (60.0, -40.0), "source": (10.0, -20.0)})
    np.testing.assert_allclose(info["position"], [60.0, -40.0])
    np.testing.assert_allclose(info["source"], [10.0, -20.0])
    pos, _ = env.task.sim.filaments()
    assert np.hypot(pos[:, 0] - 10.0, pos[:, 1] + 20.0).min() < 1.0  # filaments come from the new source


def test_random_start_is_inside_the_area_and_away_from_the_source():
    env = PlumeTrackingEnv(zigzag_presearch=False)
    for seed in range(20):
        _, info = env.reset(seed=seed)
        x, y = info["position"]
        assert 5.0 <= x <= 95.0 and -45.0 <= y <= 45.0 and info["distance_to_source"] >= 10.0


def test_set_zeta_changes_the_running_plume():
    env = PlumeTrackingEnv(zeta=2.0)
    env.reset(seed=0)
    env.set_zeta(5.0)
    assert env.zeta == 5.0 and env.task.sim.gain[0] == pytest.approx(0.2 * 5.0**1.5)


@pytest.mark.parametrize("render_mode", ["rgb_array"])
def test_render_returns_rgb_array_of_declared_size(render_mode):
    from sb3_plume.envs.rendering import FRAME_SIZE

    env = gym.make(ENV_ID, render_mode=render_mode)
    env.reset(seed=0)
    env.step(np.zeros(1, np.float32))
    frame = env.render()
    assert frame.shape == (FRAME_SIZE, FRAME_SIZE, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # something was drawn
    assert env.metadata["render_fps"] > 0
    env.close()


def test_vec_env_matches_single_envs():
    venv = PlumeTrackingVecEnv(n_envs=3, zeta=4.0, zigzag_presearch=True)
    venv.seed(10)
    obs = venv.reset()
    singles = [PlumeTrackingEnv(zeta=4.0) for _ in range(3)]
    single_obs = np.stack([env.reset(seed=10 + i)[0] for i, env in enumerate(singles)])
    np.testing.assert_array_equal(obs, single_obs)
    actions = np.array([[0.2], [-0.5], [0.0]], np.float32)
    running = [True] * 3
    for _ in range(8):
        obs, rewards, dones, infos = venv.step(actions)
        for i, env in enumerate(singles):
            if not running[i]:
                continue
            o, r, term, trunc, _ = env.step(actions[i])
            assert rewards[i] == r and dones[i] == (term or trunc)
            np.testing.assert_array_equal(infos[i]["terminal_observation"] if dones[i] else obs[i], o)
            running[i] = not dones[i]
    venv.env_method("set_zeta", 5.0, indices=[1])
    assert venv.task.sim.configs[1].zeta == 5.0 and venv.task.sim.configs[0].zeta == 4.0


def test_docstring_example_runs():
    import doctest

    from sb3_plume.envs import plume_tracking

    failures, tried = doctest.testmod(plume_tracking, raise_on_error=False)
    assert tried > 0 and failures == 0


def test_random_source_moves_the_source_each_reset_reproducibly():
    env = gym.make("sb3_plume/PlumeTracking-v0", episodes={"random_source": True}, zigzag_presearch=False)
    sources = []
    for seed in range(20):
        _, info = env.reset(seed=seed)
        sources.append(info["source"])
        assert 5.0 <= info["source"][0] <= 95.0 and -45.0 <= info["source"][1] <= 45.0
        assert info["distance_to_source"] >= 10.0  # the start rule still holds around the drawn source
    assert len({tuple(np.round(s, 6)) for s in sources}) == 20
    _, again = env.reset(seed=3)
    np.testing.assert_array_equal(again["source"], sources[3])
    _, fixed = env.reset(seed=4, options={"source": (30.0, 10.0)})  # an explicit source still wins
    np.testing.assert_array_equal(fixed["source"], [30.0, 10.0])


def test_the_env_does_not_import_torch_or_sb3():
    """``import sb3_plume`` and ``gym.make`` stay light; the learning side loads on first use."""
    import subprocess
    import sys

    code = ("import sys, gymnasium as gym, sb3_plume; env = gym.make('sb3_plume/PlumeTracking-v0'); env.reset(seed=0); "
            "heavy = [m for m in ('torch', 'stable_baselines3') if m in sys.modules]; assert not heavy, heavy; "
            "from sb3_plume import RecurrentTD3; assert 'torch' in sys.modules; print(RecurrentTD3.__name__)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "RecurrentTD3"


def test_detection_reward_is_configurable_and_validated():
    env = PlumeTrackingEnv(detection_reward=0.25)
    env.reset(seed=0)  # the pre-search ends at the first detection, so detections follow soon
    rewards = {round(float(env.step(np.array([0.0]))[1]), 6) for _ in range(30)}
    assert 0.25 in rewards and 1.0 not in rewards
    with pytest.raises(ValueError, match="detection_reward=-1"):
        PlumeTrackingEnv(detection_reward=-1.0)


def test_config_groups_take_objects_or_mappings_and_name_unknown_fields():
    """``robot``, ``sensor`` and ``episodes`` are frozen config objects, or mappings of their fields (YAML)."""
    env = PlumeTrackingEnv(episodes=EpisodeDistribution(random_source=True), sensor={"delta_max": 400.0},
                           start=(80.0, -40.0), threshold=50.0)
    assert env.task_config.episodes.random_source and env.task_config.episodes.start == (80.0, -40.0)
    assert env.task_config.sensor == sb3_plume.envs.SensorConfig(threshold=50.0, delta_max=400.0)
    with pytest.raises(TypeError, match=r"episodes: unknown field\(s\) \['random_sorce'\]"):
        PlumeTrackingEnv(episodes={"random_sorce": True})


@pytest.mark.parametrize(("keyword", "hint"), [
    ("random_source", "a field of episodes="), ("delta_max", "a field of sensor="),
    ("observe_position", "the wrapper sb3_plume.envs.wrappers.ObservePosition"),
    ("residual_to", "the wrapper sb3_plume.envs.wrappers.ResidualControl"),
    ("teacher", "teacher labels are no longer part of the env"),
])
def test_keywords_of_earlier_versions_say_where_they_went(keyword, hint):
    with pytest.raises(TypeError, match=re.escape(hint)):
        PlumeTrackingEnv(**{keyword: True})


def test_the_constructor_takes_at_most_fifteen_keywords():
    import inspect

    parameters = inspect.signature(PlumeTrackingEnv.__init__).parameters
    assert len([p for p in parameters.values() if p.kind == p.POSITIONAL_OR_KEYWORD]) - 1 <= 15  # self


def test_the_env_computes_no_privileged_state():
    """Only the wrapper PrivilegedState computes it (tests/test_wrappers.py)."""
    env = PlumeTrackingEnv(zeta=5.0)
    _, info = env.reset(seed=0)
    assert "privileged_state" not in info
    _, _, _, _, info = env.step(np.zeros(1, np.float32))
    assert "privileged_state" not in info
    venv = PlumeTrackingVecEnv(n_envs=2)
    venv.reset()
    assert all("privileged_state" not in info for info in venv.reset_infos)
    assert all("privileged_state" not in info for info in venv.step(np.zeros((2, 1), np.float32))[3])


def test_zeta_and_wind_direction_randomization_per_reset():
    """``zeta_range`` / ``wind_angle_range`` draw a turbulence and a turned mean wind at every reset."""
    env = gym.make("sb3_plume/PlumeTracking-v0", episodes={"zeta_range": [2.0, 6.0], "wind_angle_range": (-45.0, 45.0)},
                   zigzag_presearch=False)
    sim = env.unwrapped.task.sim
    drawn = []
    for seed in range(30):
        _, info = env.reset(seed=seed)
        zeta, wind = sim.configs[0].zeta, sim.mean_wind[0].copy()
        angle = np.degrees(np.arctan2(wind[1], wind[0]))
        assert 2.0 <= zeta <= 6.0 and info["zeta"] == zeta
        assert -45.0 <= angle <= 45.0 and np.hypot(*wind) == pytest.approx(1.0)  # turned, not rescaled
        drawn.append((zeta, angle))
    zetas, angles = np.array(drawn).T
    assert zetas.std() > 0.5 and angles.std() > 10.0  # spread over the ranges, not stuck at one value
    env.reset(seed=7)
    assert (sim.configs[0].zeta, np.degrees(np.arctan2(*sim.mean_wind[0][::-1]))) == pytest.approx(drawn[7])
    # Without meander (zeta 0) the robot measures exactly the turned mean wind.
    still = gym.make("sb3_plume/PlumeTracking-v0", zigzag_presearch=False,
                     episodes={"zeta_range": [0.0, 0.0], "wind_angle_range": [30.0, 30.0]})
    obs, _ = still.reset(seed=0)
    np.testing.assert_allclose(obs[2:4], [math.cos(math.radians(30)), math.sin(math.radians(30))], atol=1e-5)
    plain = gym.make("sb3_plume/PlumeTracking-v0", zigzag_presearch=False)
    plain.reset(seed=0)
    assert plain.unwrapped.task.sim.configs[0].zeta == 2.0  # off by default: the paper's fixed conditions


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"zeta_range": [5.0, 2.0]}, "zeta_range=(5.0, 2.0)"),
    ({"zeta_range": [2.0, 11.0]}, "<= 10.0"),
    ({"zeta_range": [3.0]}, "(low, high)"),
    ({"wind_angle_range": [-200.0, 0.0]}, "-180.0 <= low"),
])
def test_randomization_ranges_are_validated(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        PlumeTrackingEnv(episodes=kwargs)
