"""Residual agents: the env's ``residual_to`` adds the agent's action to a base navigator's, shows the agent that
navigator's action, and an actor with ``zero_initial_action`` starts as the navigator."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_plume  # noqa: F401  (registers the env)
from sb3_plume.envs import PlumeTrackingVecEnv
from sb3_plume.experiments.evaluation import EvaluationConfig, make_env, run_trial
from sb3_plume.experiments.policies import ModelPolicy, NavigatorPolicy, build_navigator
from sb3_plume.experiments.training import split_hyperparams
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)
BASE = {"method": "surge-cast", "kwargs": {"wall_margin": 6, "lost_time": 3, "max_casts": 8}}
ENV_KWARGS = dict(observe_position=True, random_source=True, max_episode_seconds=120)


def test_a_zero_residual_drives_the_robot_as_its_navigator_does():
    residual = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **ENV_KWARGS)
    labelled = gym.make("sb3_plume/PlumeTracking-v0", teacher=BASE, **ENV_KWARGS)
    obs, _ = residual.reset(seed=3)
    plain_obs, info = labelled.reset(seed=3)
    assert residual.observation_space.shape == (8,) and obs.shape == (8,)
    steps, done = 0, False
    while not done:
        navigator_action = info["privileged_state"][-1:]
        np.testing.assert_allclose(obs[:-1], plain_obs, atol=1e-6)
        assert obs[-1] == pytest.approx(float(navigator_action[0]), abs=1e-6)  # the agent sees what it corrects
        obs, reward, terminated, truncated, _ = residual.step(np.zeros(1, dtype=np.float32))
        plain_obs, plain_reward, plain_terminated, _, info = labelled.step(navigator_action)
        assert reward == plain_reward and terminated == plain_terminated
        done = terminated or truncated
        steps += 1
    assert steps > 5


def test_the_residual_is_added_to_the_navigators_action_and_clipped():
    residual = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **ENV_KWARGS)
    plain = gym.make("sb3_plume/PlumeTracking-v0", **ENV_KWARGS)
    obs, _ = residual.reset(seed=5)
    plain.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(15):
        correction = rng.uniform(-2, 2, 1).astype(np.float32)  # beyond [-1, 1]: the sum is clipped
        executed = np.clip(obs[-1:] + correction, -1.0, 1.0)
        obs, _, terminated, truncated, _ = residual.step(correction)
        plain_obs, _, plain_terminated, _, _ = plain.step(executed)
        np.testing.assert_allclose(obs[:-1], plain_obs, atol=1e-6)
        if terminated or truncated:
            break


def test_the_batched_env_adds_each_robots_navigator_as_the_single_env_does():
    venv = PlumeTrackingVecEnv(2, residual_to=BASE, **ENV_KWARGS)
    venv.seed(7)
    batch = venv.reset()
    env = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **ENV_KWARGS)
    obs, _ = env.reset(seed=8)  # robot 1 of the batch is seeded with seed + 1
    assert venv.observation_space.shape == (8,)
    np.testing.assert_allclose(batch[1], obs, atol=1e-6)
    rng = np.random.default_rng(1)
    for _ in range(400):
        actions = rng.uniform(-0.5, 0.5, (2, 1)).astype(np.float32)
        batch, _, dones, infos = venv.step(actions)
        obs, _, terminated, truncated, _ = env.step(actions[1])
        if dones[1]:
            assert terminated or truncated
            np.testing.assert_allclose(infos[1]["terminal_observation"], obs, atol=1e-6)
            break
        np.testing.assert_allclose(batch[1], obs, atol=1e-6)
    else:
        pytest.fail("robot 1's episode did not end in 400 steps")


def test_a_bad_base_navigator_is_a_clear_error():
    with pytest.raises(ValueError, match="unknown navigator 'nope'"):
        gym.make("sb3_plume/PlumeTracking-v0", residual_to={"method": "nope"})


def test_mirroring_a_residual_agent_must_reflect_its_navigators_action():
    config = {"policy": "MlpLstmPolicy", "env_kwargs": {**ENV_KWARGS, "residual_to": BASE},
              "replay_buffer_kwargs": {"mirror_observation": [1, -1, 1, -1, 1, 1, -1, 1], "mirror_action": [-1]}}
    with pytest.raises(ValueError, match=r"mirror_observation=\[1, -1, 1, -1, 1, 1, -1, 1\] with residual_to: its "
                                         r"last 1 sign\(s\) are the navigator's action's and must equal mirror_action"):
        split_hyperparams(config)
    config["replay_buffer_kwargs"]["mirror_observation"][-1] = -1
    kwargs, env_kwargs, _ = split_hyperparams(config)
    assert kwargs["replay_buffer_kwargs"]["mirror_observation"][-1] == -1 and env_kwargs["residual_to"] == BASE


def test_a_zero_initial_actor_acts_as_its_base_navigator_and_evaluation_rebuilds_the_residual(tmp_path):
    env = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **ENV_KWARGS)
    model = RecurrentTD3("MlpLstmPolicy", env, seed=0, policy_kwargs=dict(
        net_arch=[8], features_dim=8, rnn_hidden_size=8, zero_initial_action=True))
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, state=None, episode_start=np.ones(1, dtype=bool))
    assert action.tolist() == [0.0]
    model.observation_env_kwargs = {"observe_position": True, "residual_to": BASE}
    model.save(tmp_path / "residual.zip")
    loaded = RecurrentTD3.load(tmp_path / "residual.zip", device="cpu")
    assert loaded.policy.zero_initial_action
    # The evaluation builds its env from what the model recorded: the base navigator comes back with it, and the
    # zero residual's trial is the navigator's after the same zigzag pre-search, step for step.
    policy = ModelPolicy(loaded)
    config = EvaluationConfig(zeta=2.0, episodes=1, seed=1, source=None, env_kwargs={"random_source": True})
    trial_env = make_env(config, policy)
    assert trial_env.observation_space.shape == (8,)
    record = run_trial(trial_env, policy, config, 0, 11)
    navigator = AfterPresearch(build_navigator("surge-cast", **BASE["kwargs"]))
    navigator.env_kwargs = {"observe_position": True}
    reference = run_trial(make_env(config, navigator), navigator, config, 0, 11)
    assert record.trajectory == reference.trajectory and len(record.trajectory) > 10
    assert (record.outcome, record.search_time) == (reference.outcome, reference.search_time)


class AfterPresearch(NavigatorPolicy):
    """The navigator acting from the first detection on, after the env's zigzag pre-search (as a residual's base)."""

    zigzag_presearch = True


def test_a_residual_trained_without_the_presearch_is_its_navigator_from_the_start(tmp_path):
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False)
    env = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    model = RecurrentTD3("MlpLstmPolicy", env, seed=0, policy_kwargs=dict(
        net_arch=[8], features_dim=8, rnn_hidden_size=8, zero_initial_action=True))
    model.observation_env_kwargs = {"observe_position": True, "residual_to": BASE, "zigzag_presearch": False}
    model.save(tmp_path / "own_search.zip")
    policy = ModelPolicy(RecurrentTD3.load(tmp_path / "own_search.zip", device="cpu"))
    assert policy.zigzag_presearch is False and "zigzag_presearch" not in policy.env_kwargs
    config = EvaluationConfig(zeta=2.0, episodes=1, seed=1, source=None, env_kwargs={"random_source": True})
    record = run_trial(make_env(config, policy), policy, config, 0, 11)
    # The navigator evaluated on its own: no pre-search by the env, the same trial step for step.
    navigator = NavigatorPolicy(build_navigator("surge-cast", **BASE["kwargs"]))
    navigator.env_kwargs = {"observe_position": True}
    reference = run_trial(make_env(config, navigator), navigator, config, 0, 11)
    assert record.presearch_seconds == 0.0 and len(record.trajectory) > 10
    assert record.trajectory == reference.trajectory
    assert (record.outcome, record.search_time) == (reference.outcome, reference.search_time)


def assert_gated(gated, plain, correction: float, counts, steps: int, **reset) -> None:
    """Step ``gated`` with a constant ``correction`` and ``plain`` (the same residual, ungated) with it where
    ``counts(info, env)`` says the gate is open and 0 elsewhere: the two must move alike, and both sides of the
    gate must be exercised."""
    _, info = gated.reset(seed=3, **reset)  # seed 3: a trial that finds the plume after 32 steps
    plain.reset(seed=3, **reset)
    action = np.full(1, correction, dtype=np.float32)
    alone, corrected = 0, 0
    for _ in range(steps):
        # Read before the step: the gate acts on the state the action is taken in.
        open_gate = bool(counts(info, gated.unwrapped))
        obs, reward, terminated, truncated, info = gated.step(action)
        plain_obs, plain_reward, *_ = plain.step(action if open_gate else np.zeros(1, dtype=np.float32))
        np.testing.assert_allclose(obs, plain_obs, atol=1e-6)
        assert reward == plain_reward
        alone, corrected = alone + (not open_gate), corrected + open_gate
        if terminated or truncated:
            break
    assert alone > 3 and corrected > 3


def test_after_detection_the_correction_counts_and_before_it_the_navigator_searches_alone():
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False)
    gated = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_after_detection=True, **kwargs)
    plain = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    assert_gated(gated, plain, 0.7, lambda info, _: np.isfinite(info["time_since_detection"]), 600)


def test_the_batched_env_gates_the_correction_as_the_single_env_does():
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False, residual_after_detection=True)
    venv = PlumeTrackingVecEnv(2, residual_to=BASE, **kwargs)
    venv.seed(7)
    batch = venv.reset()
    env = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    obs, _ = env.reset(seed=8)
    np.testing.assert_allclose(batch[1], obs, atol=1e-6)
    actions = np.full((2, 1), -0.6, dtype=np.float32)
    for _ in range(400):
        batch, _, dones, infos = venv.step(actions)
        obs, _, terminated, truncated, _ = env.step(actions[1])
        if dones[1]:
            np.testing.assert_allclose(infos[1]["terminal_observation"], obs, atol=1e-6)
            break
        np.testing.assert_allclose(batch[1], obs, atol=1e-6)


def test_a_gate_without_a_navigator_is_a_clear_error():
    with pytest.raises(ValueError, match=r"residual_after_detection=True needs residual_to"):
        gym.make("sb3_plume/PlumeTracking-v0", residual_after_detection=True)


def test_a_gated_residual_records_its_gate_and_evaluation_rebuilds_it(tmp_path):
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False, residual_after_detection=True)
    env = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    model = RecurrentTD3("MlpLstmPolicy", env, seed=0, policy_kwargs=dict(net_arch=[8], features_dim=8,
                                                                          rnn_hidden_size=8))
    model.observation_env_kwargs = {"observe_position": True, "residual_to": BASE, "zigzag_presearch": False,
                                    "residual_after_detection": True}
    model.save(tmp_path / "gated.zip")
    policy = ModelPolicy(RecurrentTD3.load(tmp_path / "gated.zip", device="cpu"))
    assert policy.env_kwargs["residual_after_detection"] is True
    config = EvaluationConfig(zeta=2.0, episodes=1, seed=1, source=None, env_kwargs={"random_source": True})
    trial_env = make_env(config, policy)
    assert trial_env.unwrapped.residual_after_detection


def test_near_the_walls_the_navigator_acts_alone_and_elsewhere_the_correction_counts():
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False)
    gated = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_wall_margin=10.0, **kwargs)
    plain = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    away = lambda _, env: float(env.task.wall_distance(0)) > 10.0  # noqa: E731
    # 6 m from the downwind wall, heading for it.
    assert_gated(gated, plain, 0.3, away, 300, options={"start": (94.0, -30.0), "heading": 0.0})
    venv = PlumeTrackingVecEnv(1, residual_to=BASE, residual_wall_margin=10.0, **kwargs)
    assert venv.residual_wall_margin == 10.0
    for bad in (-1.0, 50.0, float("nan")):
        with pytest.raises(ValueError, match=r"residual_wall_margin=.* must be in \[0, 50\) m"):
            gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_wall_margin=bad)
    with pytest.raises(ValueError, match=r"residual_wall_margin=\S+ needs residual_to"):
        gym.make("sb3_plume/PlumeTracking-v0", residual_wall_margin=6.0)


@pytest.mark.parametrize("delay", [10.0, 100.0])  # the clock opens the gate first / the first detection does
def test_in_its_first_seconds_before_a_detection_the_navigator_searches_alone(delay):
    kwargs = dict(ENV_KWARGS, zigzag_presearch=False)
    gated = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_delay=delay, **kwargs)
    plain = gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, **kwargs)
    assert_gated(gated, plain, 0.7, lambda info, _: np.isfinite(info["time_since_detection"]) or info["time"] >= delay,
                 600)
    venv = PlumeTrackingVecEnv(1, residual_to=BASE, residual_delay=delay, **kwargs)
    assert venv.residual_delay == delay


def test_a_delay_out_of_range_or_without_a_navigator_is_a_clear_error():
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ValueError, match=r"residual_delay=.* must be a finite number of seconds >= 0"):
            gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_delay=bad, **ENV_KWARGS)
    # Longer than the episode (a short evaluation of an agent trained with a delay) is not an error.
    assert gym.make("sb3_plume/PlumeTracking-v0", residual_to=BASE, residual_delay=121.0,
                    **ENV_KWARGS).unwrapped.residual_delay == 121.0
    with pytest.raises(ValueError, match=r"residual_delay=\S+ needs residual_to"):
        gym.make("sb3_plume/PlumeTracking-v0", residual_delay=6.0)


def in_current_keywords(hyperparams: dict) -> dict:
    """A config as today's RecurrentTD3 reads it: the experiment config predates the merge of autocast_dtype and
    autocast_heads into ``autocast`` and the move of actor_lr_scale and max_grad_norm into the policy's kwargs."""
    hyperparams = dict(hyperparams)
    policy_kwargs = eval(hyperparams.pop("policy_kwargs"), {"dict": dict})
    dtype, heads = hyperparams.pop("autocast_dtype", None), hyperparams.pop("autocast_heads", False)
    if dtype is not None:
        hyperparams["autocast"] = dtype + ("+heads" if heads else "")
    moved = [key for key in ("actor_lr_scale", "max_grad_norm") if key in hyperparams]
    policy_kwargs.update({key: hyperparams.pop(key) for key in moved})
    return {**hyperparams, "policy_kwargs": policy_kwargs}


def test_the_shipped_residual_recipe_is_the_experiment_that_trained_the_shipped_agent():
    """zoo_configs/rtd3_residual.yml is a copy (for the wheel) of the experiment config that the shipped agent's run
    names; the two may differ only in comments and the curriculum's length (its first call's 6000 episodes)."""
    import json
    from pathlib import Path

    import yaml

    from sb3_plume import pretrained
    from sb3_plume.experiments.settings import CONFIG_DIR

    shipped = yaml.safe_load((CONFIG_DIR / "rtd3_residual.yml").read_text())
    experiment = yaml.safe_load((CONFIG_DIR / "experiments" /
                                 "rtd3_residual_surge_cast_own_search_mc_wind_spread_delay_shaping.yml").read_text())
    assert shipped["sb3_plume/PlumeTracking-v0"]["curriculum"].pop("episodes") == [6000] * 4
    experiment["sb3_plume/PlumeTracking-v0"]["curriculum"].pop("episodes")
    assert in_current_keywords(shipped["sb3_plume/PlumeTracking-v0"]) == \
        in_current_keywords(experiment["sb3_plume/PlumeTracking-v0"])
    # The shipped agent's env keywords (what evaluation rebuilds) are the recipe's.
    manifest = json.loads((Path(pretrained.resolve("pretrained:rtd3_residual_plume")) / "manifest.json").read_text())
    recipe = shipped["sb3_plume/PlumeTracking-v0"]["env_kwargs"]
    assert manifest["observation_env_kwargs"] == {key: recipe[key] for key in manifest["observation_env_kwargs"]}
    assert manifest["observation_env_kwargs"]["residual_to"]["method"] == "surge-cast"
