"""Residual agents: the wrapper ``ResidualControl`` adds the agent's action to a riding navigator's, shows the agent
that navigator's action, and an actor with ``zero_initial_action`` starts as the navigator."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th

from sb3_plume.envs import PlumeTrackingEnv
from sb3_plume.envs.wrappers import ObservePosition, ResidualControl, apply_wrappers
from sb3_plume.experiments.evaluation import EvaluationConfig, make_env, run_trial
from sb3_plume.experiments.policies import ModelPolicy, NavigatorPolicy, build_navigator
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)
W = "sb3_plume.envs.wrappers."
BASE = {"method": "surge-cast", "kwargs": {"wall_margin": 6, "lost_time": 3, "max_casts": 8}}
RANDOM_SOURCE = {"episodes": {"random_source": True}}
ENV_KWARGS = dict(RANDOM_SOURCE, max_episode_seconds=120)


def plain_env(**kwargs) -> ObservePosition:
    return ObservePosition(PlumeTrackingEnv(**{**ENV_KWARGS, **kwargs}))


def residual_env(**gate) -> ResidualControl:
    kwargs = {"zigzag_presearch": gate.pop("zigzag_presearch", True)}
    return ResidualControl(plain_env(**kwargs), navigator=BASE, **gate)


def test_a_zero_residual_drives_the_robot_as_its_navigator_does():
    """Stepping a plain env with the navigator's action that ends the residual's observation moves it alike."""
    residual, plain = residual_env(), plain_env()
    obs, _ = residual.reset(seed=3)
    plain_obs, _ = plain.reset(seed=3)
    assert residual.observation_space.shape == (8,) and obs.shape == (8,)
    steps, done = 0, False
    while not done:
        np.testing.assert_array_equal(obs[:-1], plain_obs)
        navigator_action = obs[-1:]
        obs, reward, terminated, truncated, _ = residual.step(np.zeros(1, dtype=np.float32))
        plain_obs, plain_reward, plain_terminated, _, _ = plain.step(navigator_action)
        assert reward == plain_reward and terminated == plain_terminated
        done = terminated or truncated
        steps += 1
    assert steps > 5


def test_the_residual_is_added_to_the_navigators_action_and_clipped():
    residual, plain = residual_env(), plain_env()
    obs, _ = residual.reset(seed=5)
    plain.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(15):
        correction = rng.uniform(-2, 2, 1).astype(np.float32)  # beyond [-1, 1]: the sum is clipped
        executed = np.clip(obs[-1:] + correction, -1.0, 1.0)
        obs, _, terminated, truncated, _ = residual.step(correction)
        plain_obs, _, _, _, _ = plain.step(executed)
        np.testing.assert_array_equal(obs[:-1], plain_obs)
        if terminated or truncated:
            break


def test_a_bad_navigator_in_a_stack_names_the_wrapper_and_its_option():
    with pytest.raises(ValueError, match=r"^env_wrapper sb3_plume.envs.wrappers.ResidualControl: navigator="
                                         r"\{'method': 'nope'\}: unknown navigator 'nope'"):
        apply_wrappers(PlumeTrackingEnv(), [{W + "ResidualControl": {"navigator": {"method": "nope"}}}])


class AfterPresearch(NavigatorPolicy):
    """The navigator acting from the first detection on, after the env's zigzag pre-search (as a residual's base)."""

    zigzag_presearch = True


def tiny_residual_model(tmp_path, name: str, env_stack: dict, **env) -> ModelPolicy:
    model = RecurrentTD3("MlpLstmPolicy", residual_env(**env), seed=0, policy_kwargs=dict(
        net_arch=[8], features_dim=8, rnn_hidden_size=8, zero_initial_action=True))
    model.env_stack = env_stack
    model.save(tmp_path / name)
    return ModelPolicy(RecurrentTD3.load(tmp_path / name, device="cpu"))


def test_a_zero_initial_actor_acts_as_its_base_navigator_and_evaluation_rebuilds_the_residual(tmp_path):
    stack = {"env_wrapper": [W + "ObservePosition", {W + "ResidualControl": {"navigator": BASE}}], "env_kwargs": {}}
    policy = tiny_residual_model(tmp_path, "residual.zip", stack)
    assert policy.model.policy.zero_initial_action
    # The evaluation builds its env from what the model recorded: the navigator comes back with it, and the zero
    # residual's trial is the navigator's after the same zigzag pre-search, step for step.
    config = EvaluationConfig(zeta=2.0, episodes=1, seed=1, source=None, env_kwargs=RANDOM_SOURCE)
    trial_env = make_env(config, policy)
    assert trial_env.observation_space.shape == (8,)
    record = run_trial(trial_env, policy, config, 0, 11)
    navigator = AfterPresearch(build_navigator("surge-cast", **BASE["kwargs"]))
    reference = run_trial(make_env(config, navigator), navigator, config, 0, 11)
    assert record.trajectory == reference.trajectory and len(record.trajectory) > 10
    assert (record.outcome, record.search_time) == (reference.outcome, reference.search_time)


def test_a_residual_trained_without_the_presearch_is_its_navigator_from_the_start(tmp_path):
    stack = {"env_wrapper": [W + "ObservePosition", {W + "ResidualControl": {"navigator": BASE}}],
             "env_kwargs": {"zigzag_presearch": False}}
    policy = tiny_residual_model(tmp_path, "own_search.zip", stack, zigzag_presearch=False)
    assert policy.zigzag_presearch is False and "zigzag_presearch" not in policy.env_kwargs
    config = EvaluationConfig(zeta=2.0, episodes=1, seed=1, source=None, env_kwargs=RANDOM_SOURCE)
    record = run_trial(make_env(config, policy), policy, config, 0, 11)
    # The navigator evaluated on its own: no pre-search by the env, the same trial step for step.
    navigator = NavigatorPolicy(build_navigator("surge-cast", **BASE["kwargs"]))
    reference = run_trial(make_env(config, navigator), navigator, config, 0, 11)
    assert record.presearch_seconds == 0.0 and len(record.trajectory) > 10
    assert record.trajectory == reference.trajectory
    assert (record.outcome, record.search_time) == (reference.outcome, reference.search_time)


def assert_gated(gated, plain, correction: float, counts, steps: int, **reset) -> None:
    """Step ``gated`` with a constant ``correction`` and ``plain`` (the same residual, ungated) with it where
    ``counts(info)`` says the gate is open and 0 elsewhere: the two must move alike, and both sides of the gate must
    be exercised."""
    _, info = gated.reset(seed=3, **reset)  # seed 3: a trial that finds the plume after 32 steps
    plain.reset(seed=3, **reset)
    action = np.full(1, correction, dtype=np.float32)
    alone, corrected = 0, 0
    for _ in range(steps):
        # Read before the step: the gate acts on the state the action is taken in.
        open_gate = bool(counts(info))
        obs, reward, terminated, truncated, info = gated.step(action)
        plain_obs, plain_reward, *_ = plain.step(action if open_gate else np.zeros(1, dtype=np.float32))
        np.testing.assert_array_equal(obs, plain_obs)
        assert reward == plain_reward
        alone, corrected = alone + (not open_gate), corrected + open_gate
        if terminated or truncated:
            break
    assert alone > 3 and corrected > 3


def test_after_detection_the_correction_counts_and_before_it_the_navigator_searches_alone():
    gated = residual_env(zigzag_presearch=False, after_detection=True)
    assert_gated(gated, residual_env(zigzag_presearch=False), 0.7,
                 lambda info: np.isfinite(info["time_since_detection"]), 600)


def test_near_the_walls_the_navigator_acts_alone_and_elsewhere_the_correction_counts():
    gated = residual_env(zigzag_presearch=False, wall_margin=10.0)
    # 6 m from the downwind wall, heading for it.
    assert_gated(gated, residual_env(zigzag_presearch=False), 0.3, lambda info: info["wall_distance"] > 10.0, 300,
                 options={"start": (94.0, -30.0), "heading": 0.0})
    for bad in (-1.0, 50.0, float("nan")):
        with pytest.raises(ValueError, match=r"ResidualControl wall_margin=.* must be in \[0, 50\) m"):
            residual_env(wall_margin=bad)


@pytest.mark.parametrize("delay", [10.0, 100.0])  # the clock opens the gate first / the first detection does
def test_in_its_first_seconds_before_a_detection_the_navigator_searches_alone(delay):
    gated = residual_env(zigzag_presearch=False, delay=delay)
    assert_gated(gated, residual_env(zigzag_presearch=False), 0.7,
                 lambda info: np.isfinite(info["time_since_detection"]) or info["time"] >= delay, 600)


def test_a_delay_out_of_range_is_a_clear_error():
    for bad in (-1.0, float("inf"), float("nan")):
        with pytest.raises(ValueError, match=r"ResidualControl delay=.* must be a finite number of seconds >= 0"):
            residual_env(delay=bad)
    # Longer than the episode (a short evaluation of an agent trained with a delay) is not an error.
    assert residual_env(delay=121.0).gate["delay"] == 121.0


def test_the_shipped_residual_agent_records_the_stack_of_its_recipe():
    """What evaluation rebuilds for pretrained:rtd3_residual_plume is the policy part of zoo_configs/rtd3_residual.yml:
    its observation and control wrappers and its pre-search setting (not the critic's or the reward's aids)."""
    import json
    from pathlib import Path

    from sb3_plume import pretrained
    from sb3_plume.envs.wrappers.stack import policy_stack, wrapper_names
    from sb3_plume.experiments.settings import CONFIG_DIR, load_hyperparams

    recipe = load_hyperparams(CONFIG_DIR / "rtd3_residual.yml", "rtd3")
    manifest = json.loads((Path(pretrained.resolve("pretrained:rtd3_residual_plume")) / "manifest.json").read_text())
    expected = policy_stack(recipe["env_wrapper"], recipe["env_kwargs"])
    assert {"env_wrapper": manifest["env_wrapper"], "env_kwargs": manifest["env_kwargs"]} == expected
    assert wrapper_names(manifest["env_wrapper"]) == ["ObservePosition", "ObserveWindSpread", "LogDelta",
                                                      "ResidualControl"]


def test_export_names_an_rtd3_run_on_a_riding_navigator_rtd3_residual(tmp_path, capsys):
    """``sb3_plume export`` of an rtd3 run whose env runs ``ResidualControl`` names it method ``rtd3-residual`` (its
    README's Use line), ``--method rtd3`` names it rtd3 (the same model class), and another method is refused."""
    from test_train_cli import small_config

    from sb3_plume.cli.main import main
    from sb3_plume.experiments.curriculum import run_training
    from sb3_plume.experiments.settings import TrainSettings

    config = small_config("rtd3", tmp_path, env_wrapper=[{W + "ResidualControl": {"navigator": BASE}}])
    run_training(TrainSettings(algo="rtd3", stage="1", config=config, episodes=2, output=tmp_path / "run",
                               eval_episodes=0, progress=False))
    for extra, method in (([], "rtd3-residual"), (["--method", "rtd3"], "rtd3")):
        out = tmp_path / f"agent_{method}"
        assert main(["export", str(tmp_path / "run"), "agent", "--stage", "1", "--out", str(out), *extra]) == 0
        assert f"`sb3_plume evaluate --method {method} --model {out} --zeta 5`" in (out / "README.md").read_text()
    assert main(["export", str(tmp_path / "run"), "agent", "--stage", "1", "--out", str(tmp_path / "x"),
                 "--method", "dagger"]) == 2
    assert "--method dagger: a rtd3 model exports as rtd3 or rtd3-residual" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
