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
from sb3_plume.envs.task import REWARD_FAILURE, REWARD_FOUND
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
    env = gym.make("sb3_plume/PlumeTracking-v0", random_source=True, zigzag_presearch=False)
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


@pytest.mark.parametrize("policy", ["random", "straight"])
def test_distance_shaping_adds_the_same_discounted_return_to_every_episode(policy):
    """Potential-based shaping telescopes: discounted shaped minus plain return = k * start distance."""
    gamma, k = 0.95, 0.2
    rng = np.random.default_rng(0)
    for seed in range(3):
        returns, starts = [], []
        actions = rng.uniform(-1, 1, 400) if policy == "random" else np.zeros(400)  # the same episode twice
        for shaping in (0.0, k):
            env = PlumeTrackingEnv(detection_reward=0.1, distance_shaping=shaping, shaping_gamma=gamma)
            _, info = env.reset(seed=seed)
            starts.append(info["distance_to_source"])
            total, t, done = 0.0, 0, False
            while not done:
                _, reward, terminated, truncated, info = env.step(actions[t:t + 1])
                total += gamma**t * reward
                t, done = t + 1, terminated or truncated
            returns.append(total)
        assert starts[0] == starts[1]
        assert returns[1] - returns[0] == pytest.approx(k * starts[0], rel=1e-9, abs=1e-9)


def test_distance_shaping_settings_are_validated():
    with pytest.raises(ValueError, match=r"distance_shaping=-0.1 is outside the accepted range \[0, 1000\]"):
        PlumeTrackingEnv(distance_shaping=-0.1)
    with pytest.raises(ValueError, match=r"shaping_gamma=1.5 is outside the accepted range \(0, 1\]"):
        PlumeTrackingEnv(distance_shaping=0.1, shaping_gamma=1.5)


def test_observe_position_appends_the_scaled_position():
    env = PlumeTrackingEnv(observe_position=True)
    assert env.observation_space.shape == (7,)
    gym_check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=1)
    for _ in range(20):
        x, y = info["position"]
        np.testing.assert_allclose(obs[5:], [(x - 50.0) / 50.0, y / 50.0], rtol=1e-5, atol=1e-6)
        obs, _, terminated, truncated, info = env.step(np.array([0.3]))
        assert env.observation_space.contains(obs)
        if terminated or truncated:
            break
    # The first five components are the paper's.
    obs5, _ = PlumeTrackingEnv().reset(seed=1)
    obs7, _ = PlumeTrackingEnv(observe_position=True).reset(seed=1)
    np.testing.assert_array_equal(obs5, obs7[:5])


def test_log_delta_encoding_maps_the_time_since_detection():
    """``delta_encoding="log"``: log(1 + delta) / log(1 + delta_max), 1 before any detection, the rest unchanged."""
    linear = PlumeTrackingEnv(zeta=5.0, delta_max=400.0)
    log = PlumeTrackingEnv(zeta=5.0, delta_max=400.0, delta_encoding="log")
    gym_check_env(log, skip_render_check=True)
    obs_lin, _ = linear.reset(seed=3)
    obs_log, _ = log.reset(seed=3)
    seen = set()
    for _ in range(60):
        delta = float(log.unwrapped.task.time_since_detection(np.array([0]))[0])
        np.testing.assert_array_equal(obs_lin[[0, 1, 2, 3]], obs_log[[0, 1, 2, 3]])  # same trial, same robot
        expected = 1.0 if not math.isfinite(delta) else math.log1p(min(delta, 400.0)) / math.log1p(400.0)
        assert obs_log[4] == pytest.approx(expected, abs=1e-6)
        assert obs_lin[4] == pytest.approx(1.0 if not math.isfinite(delta) else min(delta, 400.0) / 400.0, abs=1e-6)
        seen.add(round(delta))
        action = np.array([0.2], dtype=np.float32)
        obs_lin, _, done_lin, _, _ = linear.step(action)
        obs_log, _, done_log, _, _ = log.step(action)
        assert done_lin == done_log
        if done_log:
            break
    assert len(seen) > 3  # the trial met odour and lost it, so delta took several values
    # 3 s after a loss: 0.0075 linearly, 0.23 on the log scale.
    assert math.log1p(3.0) / math.log1p(400.0) == pytest.approx(0.231, abs=1e-3)


def test_bad_delta_encoding_is_rejected():
    with pytest.raises(ValueError, match=r"delta_encoding='cubic' must be one of \('linear', 'log'\)"):
        PlumeTrackingEnv(delta_encoding="cubic")


def test_zeta_and_wind_direction_randomization_per_reset():
    """``zeta_range`` / ``wind_angle_range`` draw a turbulence and a turned mean wind at every reset."""
    env = gym.make("sb3_plume/PlumeTracking-v0", zeta_range=[2.0, 6.0], wind_angle_range=(-45.0, 45.0),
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
    still = gym.make("sb3_plume/PlumeTracking-v0", zeta_range=[0.0, 0.0], wind_angle_range=[30.0, 30.0],
                     zigzag_presearch=False)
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
        PlumeTrackingEnv(**kwargs)
