"""The research aids of sb3_plume.envs.wrappers: each gymnasium wrapper, its vector twin, and the stack as data."""

import math

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv
from sb3_plume.envs.wrappers import (
    PRIVILEGED_STATE_DIM,
    DistanceShaping,
    LogDelta,
    ObservePosition,
    ObserveWindSpread,
    PrivilegedState,
    ResidualControl,
    apply_wrappers,
    parse_wrapper_stack,
)
from sb3_plume.envs.wrappers.stack import stack_from_observation_env_kwargs

W = "sb3_plume.envs.wrappers."
NAVIGATOR = {"method": "surge-cast", "kwargs": {"wall_margin": 6, "lost_time": 3}}
#: (wrapper stack, env keywords): each aid alone, and the shipped residual agent's stack.
STACKS = {
    "position": ([W + "ObservePosition"], {}),
    "log_delta": ([{W + "LogDelta": {"delta_max": 400}}], {"zeta": 5.0}),
    "wind_spread": ([W + "ObserveWindSpread"], {"zeta": 5.0, "zigzag_presearch": False}),
    "residual": ([{W + "ResidualControl": {"navigator": NAVIGATOR, "wall_margin": 6, "delay": 20}}],
                 {"zigzag_presearch": False}),
    "privileged": ([W + "PrivilegedState"], {}),
    "wind_frame": ([{W + "LogDelta": {"delta_max": 400}}, W + "WindFrameObservation", W + "PrivilegedState"],
                   {"zeta": 5.0, "mean_wind": (0.0, -1.0), "episodes": {"random_source": True}}),
    "shaping": ([{W + "DistanceShaping": {"k": 0.2, "gamma": 0.99}}], {"timeout_is_terminal": False}),
    "residual_agent": ([W + "ObservePosition", W + "ObserveWindSpread", {W + "LogDelta": {"delta_max": 400}},
                        {W + "ResidualControl": {"navigator": NAVIGATOR, "after_detection": True}},
                        W + "PrivilegedState"], {"zigzag_presearch": False, "episodes": {"random_source": True}}),
}


@pytest.mark.parametrize("name", sorted(STACKS))
def test_each_wrapper_and_its_vector_twin_give_the_same_episodes(name):
    """The same seeded episodes, across automatic resets: observations, rewards, terminal observations and the
    privileged state agree bit for bit (rewards up to the batch's float32)."""
    stack, env_kwargs = STACKS[name]
    n, seed = 3, 11
    kwargs = {"max_episode_seconds": 40, **env_kwargs}
    venv = apply_wrappers(PlumeTrackingVecEnv(n, **kwargs), stack)
    venv.seed(seed)
    singles = [apply_wrappers(PlumeTrackingEnv(**kwargs), stack) for _ in range(n)]
    assert venv.observation_space == singles[0].observation_space
    obs = venv.reset()
    firsts = [env.reset(seed=seed + i) for i, env in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.stack([o for o, _ in firsts]))
    for i, (_, info) in enumerate(firsts):
        np.testing.assert_array_equal(venv.unwrapped.reset_infos[i].get("privileged_state"),
                                      info.get("privileged_state"))
    rng = np.random.default_rng(0)
    episodes_ended = 0
    for _ in range(90):
        actions = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        obs, rewards, dones, infos = venv.step(actions)
        for i, env in enumerate(singles):
            o, r, terminated, truncated, info = env.step(actions[i])
            assert dones[i] == (terminated or truncated)
            assert rewards[i] == np.float32(r)
            np.testing.assert_array_equal(infos[i]["terminal_observation"] if dones[i] else obs[i], o)
            np.testing.assert_array_equal(infos[i].get("privileged_state"), info.get("privileged_state"))
            if dones[i]:
                episodes_ended += 1
                o, info = env.reset()  # the batch resets from the same generator
                np.testing.assert_array_equal(obs[i], o)
                np.testing.assert_array_equal(venv.unwrapped.reset_infos[i].get("privileged_state"),
                                              info.get("privileged_state"))
    assert episodes_ended >= n  # the automatic resets were exercised


def test_privileged_state_only_with_its_wrapper():
    _, info = PlumeTrackingEnv().reset(seed=0)
    assert "privileged_state" not in info
    env = PrivilegedState(PlumeTrackingEnv(source=(20.0, 0.0), max_episode_seconds=200))
    _, info = env.reset(seed=0, options={"start": (80.0, -40.0)})
    state = info["privileged_state"]
    assert state.dtype == np.float32 and state.shape == (PRIVILEGED_STATE_DIM,)
    x, y = info["position"]
    np.testing.assert_allclose(state[:4], [(20.0 - x) / 50.0, -y / 50.0, (x - 50.0) / 50.0, y / 50.0], rtol=1e-5)
    assert state[4] == pytest.approx((200.0 - info["time"]) / 200.0)
    assert state[5] == pytest.approx(0.2) and state[6] == pytest.approx(info["wall_distance"] / 50.0)


def test_observe_position_appends_the_scaled_position():
    env = ObservePosition(PlumeTrackingEnv())
    assert env.observation_space.shape == (7,)
    with pytest.warns(UserWarning, match="different from the unwrapped version"):  # the checker's note on wrappers
        gym_check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=1)
    plain, _ = PlumeTrackingEnv().reset(seed=1)
    np.testing.assert_array_equal(obs[:5], plain)  # the first five are the paper's
    for _ in range(20):
        x, y = info["position"]
        np.testing.assert_allclose(obs[5:], [(x - 50.0) / 50.0, y / 50.0], rtol=1e-5, atol=1e-6)
        obs, _, terminated, truncated, info = env.step(np.array([0.3]))
        if terminated or truncated:
            break


def test_log_delta_maps_the_time_since_detection():
    """log(1 + delta) / log(1 + delta_max), 1 before any detection; the other components unchanged."""
    linear, log = PlumeTrackingEnv(zeta=5.0), LogDelta(PlumeTrackingEnv(zeta=5.0), delta_max=400.0)
    with pytest.warns(UserWarning, match="different from the unwrapped version"):
        gym_check_env(log, skip_render_check=True)
    (obs_lin, _), (obs_log, info) = linear.reset(seed=3), log.reset(seed=3)
    seen = set()
    for _ in range(60):
        delta = info["time_since_detection"]
        np.testing.assert_array_equal(obs_lin[:4], obs_log[:4])
        expected = 1.0 if not math.isfinite(delta) else math.log1p(min(delta, 400.0)) / math.log1p(400.0)
        assert obs_log[4] == pytest.approx(expected, abs=1e-6)
        seen.add(round(delta) if math.isfinite(delta) else -1)
        obs_lin, _, done, _, _ = linear.step(np.array([0.2], np.float32))
        obs_log, _, _, _, info = log.step(np.array([0.2], np.float32))
        if done:
            break
    assert len(seen) > 3  # the trial met odour and lost it
    with pytest.raises(ValueError, match=r"LogDelta delta_max=0 is outside the accepted range \(0, 1000000\] s"):
        LogDelta(PlumeTrackingEnv(), delta_max=0)


def test_wind_spread_is_zero_for_a_steady_wind_and_grows_with_turbulence():
    steady = ObserveWindSpread(PlumeTrackingEnv(zeta=0.0, zigzag_presearch=False))
    obs, _ = steady.reset(seed=0)
    for _ in range(30):
        obs, *_ = steady.step(np.zeros(1, np.float32))
    assert obs[5] == pytest.approx(0.0, abs=1e-3)
    spreads = []
    for zeta in (2.0, 6.0):
        env = ObserveWindSpread(PlumeTrackingEnv(zeta=zeta, zigzag_presearch=False, max_episode_seconds=400))
        values = []
        for seed in range(4):
            obs, _ = env.reset(seed=seed, options={"start": (80.0, 0.0), "heading": math.pi / 2})
            for _ in range(60):
                obs, _, terminated, truncated, _ = env.step(np.zeros(1, np.float32))
                if terminated or truncated:
                    break
            values.append(obs[5])
        spreads.append(np.median(values))
    assert spreads[1] > spreads[0] > 0.0


def test_distance_shaping_adds_the_same_discounted_return_to_every_episode():
    """Potential-based shaping telescopes: discounted shaped minus plain return = k * start distance."""
    gamma, k = 0.95, 0.2
    rng = np.random.default_rng(0)
    for seed in range(3):
        actions, returns, starts = rng.uniform(-1, 1, 400), [], []
        for env in (PlumeTrackingEnv(detection_reward=0.1), DistanceShaping(PlumeTrackingEnv(detection_reward=0.1),
                                                                            k=k, gamma=gamma)):
            _, info = env.reset(seed=seed)
            starts.append(info["distance_to_source"])
            total, t, done = 0.0, 0, False
            while not done:
                _, reward, terminated, truncated, info = env.step(actions[t:t + 1])
                total += gamma**t * reward
                t, done = t + 1, terminated or truncated
            returns.append(total)
        assert returns[1] - returns[0] == pytest.approx(k * starts[0], rel=1e-9, abs=1e-9)
    with pytest.raises(ValueError, match=r"DistanceShaping gamma=1.5 is outside the accepted range \(0, 1\]"):
        DistanceShaping(PlumeTrackingEnv(), k=0.1, gamma=1.5)


def test_a_residual_agent_that_outputs_zero_is_its_navigator():
    from sb3_plume.experiments.evaluation import EvaluationConfig, make_env, run_trial
    from sb3_plume.experiments.policies import PolicySpec

    env = ResidualControl(PlumeTrackingEnv(zigzag_presearch=False, max_episode_seconds=400), navigator=NAVIGATOR)
    assert env.observation_space.shape == (6,)
    obs, info = env.reset(seed=2, options={"start": (80.0, -40.0)})
    navigator = PolicySpec("surge-cast", kwargs=NAVIGATOR["kwargs"]).build()
    config = EvaluationConfig(episodes=1, zeta=2.0, max_seconds=400)
    alone = run_trial(make_env(config, navigator), navigator, config, 0, 2)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(np.zeros(1, np.float32))
        done = terminated or truncated
    assert info["time"] == alone.end_time and bool(info["is_success"]) == alone.success


def test_bad_residual_navigator_names_its_option():
    with pytest.raises(ValueError, match=r"^navigator=\{'method': 'nope'\}: unknown navigator 'nope'"):
        ResidualControl(PlumeTrackingEnv(), navigator={"method": "nope"})
    with pytest.raises(ValueError, match=r"ResidualControl wall_margin=60 must be in \[0, 50\) m"):
        ResidualControl(PlumeTrackingEnv(), navigator=NAVIGATOR, wall_margin=60)


@pytest.mark.parametrize(("spec", "message"), [
    (["sb3_plume.envs.wrappers.ObservePositon"], "env_wrapper: unknown wrapper 'sb3_plume.envs.wrappers.ObservePositon'"
                                                  "; accepted: sb3_plume.envs.wrappers.ObservePosition"),
    ([{W + "LogDelta": {"delta": 4}}], "env_wrapper sb3_plume.envs.wrappers.LogDelta: got an unexpected keyword "
                                       "argument 'delta' (accepted keywords: delta_max)"),
    ([{W + "ResidualControl": {}}], "missing a required argument: 'navigator'"),
])
def test_bad_wrapper_names_and_keywords_give_one_clear_line(spec, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")) as caught:
        parse_wrapper_stack(spec)
    assert "\n" not in str(caught.value)


def test_old_observation_keywords_map_onto_the_stack():
    old = {"observe_position": True, "observe_wind_spread": True, "delta_max": 400, "delta_encoding": "log",
           "residual_to": NAVIGATOR, "zigzag_presearch": False, "residual_wall_margin": 6, "residual_delay": 60}
    assert stack_from_observation_env_kwargs(old) == {
        "env_wrapper": [{W + "ObservePosition": {}}, {W + "ObserveWindSpread": {}},
                        {W + "LogDelta": {"delta_max": 400}},
                        {W + "ResidualControl": {"navigator": NAVIGATOR, "wall_margin": 6, "delay": 60}}],
        "env_kwargs": {"zigzag_presearch": False}}
    assert stack_from_observation_env_kwargs({"delta_max": 50}) == {"env_wrapper": [],
                                                                    "env_kwargs": {"sensor": {"delta_max": 50}}}
    with pytest.raises(ValueError, match=r"unknown keyword\(s\) \['observe_pose'\]"):
        stack_from_observation_env_kwargs({"observe_pose": True})
