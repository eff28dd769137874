"""What keeps a curriculum from forgetting, and the training path's handling of pre-searches that end an episode."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml

from sb3_plume.envs import PLUME_TRACKING_ID, PlumeTrackingEnv
from sb3_plume.experiments.curriculum import REPLAY_BUFFER_FILE, run_training
from sb3_plume.experiments.settings import CONFIG_DIR, CurriculumOptions, TrainSettings
from sb3_plume.experiments.training import make_training_env

TINY_RTD3 = {"buffer_size": 20_000, "batch_size": 4, "n_envs": 1, "train_freq": [1, "episode"],
             "gradient_steps_per_episode": None, "sequence_length": None, "burn_in": 0,
             "policy_kwargs": "dict(net_arch=[16], features_dim=16, rnn_hidden_size=16)"}


def config(folder: Path, curriculum: dict | None = None, **overrides) -> Path:
    data = yaml.safe_load((CONFIG_DIR / "rtd3.yml").read_text())
    data[PLUME_TRACKING_ID].update(TINY_RTD3, **overrides)
    data[PLUME_TRACKING_ID].pop("curriculum", None)
    if curriculum is not None:
        data[PLUME_TRACKING_ID]["curriculum"] = curriculum
    path = folder / "config.yml"
    path.write_text(yaml.safe_dump(data))
    return path


def two_stages(tmp_path: Path, curriculum: dict | None, episodes=(6, 6, 1, 1), **overrides) -> list[dict]:
    settings = TrainSettings(algo="rtd3", stage="1", config=config(tmp_path, curriculum, **overrides),
                             episodes=episodes, warmup_fraction=0.5, output=tmp_path / "run", checkpoint_every=0,
                             eval_every=0, eval_episodes=0, progress=False)
    first = run_training(settings)
    from dataclasses import replace
    return first + run_training(replace(settings, stage="2"))


def test_the_paper_starts_each_stage_from_an_empty_buffer_and_the_option_keeps_it(tmp_path):
    (tmp_path / "plain").mkdir()
    plain = two_stages(tmp_path / "plain", None)
    assert plain[1]["replay_buffer_from"] is None
    # Its own steps only (the step that the stage callback stops on is counted but never stored).
    assert 0 <= plain[1]["timesteps"] - plain[0]["timesteps"] - plain[1]["replay_buffer_size"] <= 1
    (tmp_path / "kept").mkdir()
    kept = two_stages(tmp_path / "kept", {"keep_replay_buffer": True})
    stage1, stage2 = tmp_path / "kept" / "run" / "stage1", tmp_path / "kept" / "run" / "stage2"
    assert kept[1]["replay_buffer_from"] == str(stage1 / REPLAY_BUFFER_FILE)
    # Stage 2's buffer holds stage 1's transitions and its own; stage 1's file is handed over and removed.
    steps_in_stage2 = kept[1]["timesteps"] - kept[0]["timesteps"]
    assert 0 <= kept[0]["replay_buffer_size"] + steps_in_stage2 - kept[1]["replay_buffer_size"] <= 1
    assert not (stage1 / REPLAY_BUFFER_FILE).exists() and (stage2 / REPLAY_BUFFER_FILE).exists()


def test_keeping_the_buffer_needs_the_previous_stage_to_have_kept_it(tmp_path):
    settings = TrainSettings(algo="rtd3", stage="1", config=config(tmp_path, None), episodes=(2, 2, 1, 1),
                             output=tmp_path / "run", checkpoint_every=0, eval_every=0, eval_episodes=0,
                             progress=False)
    run_training(settings)
    from dataclasses import replace
    with pytest.raises(FileNotFoundError, match="was trained without it"):
        run_training(replace(settings, stage="2", config=config(tmp_path, {"keep_replay_buffer": True})))


def test_a_policy_warmup_lets_the_loaded_policy_act_without_updates(tmp_path):
    from stable_baselines3.common.callbacks import BaseCallback

    from sb3_plume.experiments.callbacks import NEVER

    class Spy(BaseCallback):
        def __init__(self):
            super().__init__()
            self.rows = []

        def _on_step(self):
            self.rows.append((self.model._episode_num, self.model.warmup_acts_with_policy,
                              self.model.learning_starts, self.model._n_updates))
            return True

    settings = TrainSettings(algo="rtd3", stage="1", config=config(tmp_path, {"stage_warmup": "policy"}),
                             episodes=(3, 4, 1, 1), warmup_fraction=0.5, output=tmp_path / "run", checkpoint_every=0,
                             eval_every=0, eval_episodes=0, progress=False)
    first_spy, spy = Spy(), Spy()
    stage1 = run_training(settings, extra_callbacks=[first_spy])
    from dataclasses import replace
    run_training(replace(settings, stage="2"), extra_callbacks=[spy])
    assert not any(row[1] for row in first_spy.rows)  # stage 1 warms up at random, as the paper does
    assert stage1[0]["warmup_episodes"] == 2
    flags = [row[1] for row in spy.rows]
    end = flags.index(False)  # the warm-up's two episodes, then the policy acts and learns as usual
    assert end > 0 and all(flags[:end]) and not any(flags[end:])
    warm, after = spy.rows[:end], spy.rows[end:]
    assert all(starts == NEVER for _, _, starts, _ in warm)
    assert {updates for *_, updates in warm} == {0} and after[-1][3] > 0


def test_sample_action_during_a_policy_warmup_is_the_policy_action():
    from stable_baselines3.common.env_util import make_vec_env

    from sb3_plume.recurrent_td3 import RecurrentTD3

    model = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), learning_starts=10**9, seed=0,
                         policy_kwargs=dict(net_arch=[8], features_dim=8, rnn_hidden_size=8))
    model._setup_learn(100)
    random_action, _ = model._sample_action(model.learning_starts)
    model._last_rnn_states = model.policy.initial_state(1)
    model.warmup_acts_with_policy = True
    obs = th.as_tensor(model._last_obs, dtype=th.float32)
    expected = model.policy.act(obs, model.policy.initial_state(1)).detach().numpy()
    _, buffer_action = model._sample_action(model.learning_starts)
    np.testing.assert_allclose(buffer_action, expected, rtol=1e-5)
    assert not np.allclose(random_action, model.policy.unscale_action(expected))


def test_replayed_zetas_are_drawn_with_their_probability_and_otherwise_the_stage_zeta():
    env = PlumeTrackingEnv(zeta=4.0, episodes={"replay_zetas": [2.0, 3.0], "replay_zeta_probability": 0.5})
    seen = []
    for seed in range(40):
        env.reset(seed=seed)
        seen.append(env.unwrapped.task.sim.configs[0].zeta)
    counts = {z: seen.count(z) for z in set(seen)}
    assert set(counts) == {2.0, 3.0, 4.0} and 10 <= counts[4.0] <= 30
    env.unwrapped.set_zeta(5.0)  # a new stage's zeta is what the resets fall back to
    assert {env.reset(seed=s)[1]["zeta"] for s in range(40)} == {2.0, 3.0, 5.0}
    always = PlumeTrackingEnv(zeta=4.0, episodes={"replay_zetas": [2.0], "replay_zeta_probability": 1.0})
    assert {always.reset(seed=s)[1]["zeta"] for s in range(5)} == {2.0}


def test_the_curriculum_replays_the_earlier_stages_zetas(tmp_path):
    (tmp_path / "replay").mkdir()
    stages = two_stages(tmp_path / "replay", {"replay_earlier_zetas": 0.5})
    assert "replay_zetas" not in stages[0]["env_kwargs"].get("episodes", {})
    episodes = stages[1]["env_kwargs"]["episodes"]
    assert episodes["replay_zetas"] == [2.0] and episodes["replay_zeta_probability"] == 0.5


@pytest.mark.parametrize(("section", "message"), [
    ({"keep_buffer": True}, "unknown keys"),
    ({"episodes": [10, 10]}, "must be 4 whole numbers"),
    ({"stage_warmup": "noise"}, "must be one of"),
    ({"replay_earlier_zetas": 1.5}, r"must be a probability in \[0, 1\]"),
    ({"keep_replay_buffer": "yes"}, "must be true or false"),
])
def test_bad_curriculum_options_are_named(section, message):
    with pytest.raises(ValueError, match=message):
        CurriculumOptions.from_config(section)


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(replay_zetas=[2.0, 11.0], replay_zeta_probability=0.5), r"must be turbulences in \[0, 10"),
    (dict(replay_zeta_probability=0.3), "needs replay_zetas"),
    (dict(replay_zetas=[2.0], replay_zeta_probability=-0.1), r"must be in \[0, 1\]"),
])
def test_bad_replay_settings_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        PlumeTrackingEnv(episodes=kwargs)


def test_training_envs_skip_episodes_the_presearch_already_ended():
    """A 25-s episode often ends in the zigzag before any detection: training must never hand it to the agent."""
    kwargs = {"max_episode_seconds": 25, "episodes": {"random_source": True}}
    env = make_training_env(2.0, seed=3, env_kwargs=kwargs)
    task = env.envs[0].unwrapped.task
    skipped = 0
    for _ in range(20):
        env.reset()
        assert task.time[0] < 25 and task.detected[0] and not task.presearch_ended(0)
        skipped += task.presearch_skipped[0]
    assert skipped > 0  # with such short episodes many are skipped (the count reaches the training log)
    # The evaluation's env (the default) hands such episodes over, to be scored at reset.
    plain = gym_env(**kwargs)
    ended = 0
    for seed in range(20):
        plain.reset(seed=seed)
        ended += plain.unwrapped.task.presearch_ended(0)
    assert ended > 0


def gym_env(**kwargs):
    import gymnasium as gym

    return gym.make(PLUME_TRACKING_ID, **kwargs)


def test_the_training_log_counts_the_skipped_episodes(tmp_path):
    settings = TrainSettings(algo="rtd3", stage="1", config=config(tmp_path, None), episodes=6,
                             output=tmp_path / "run", checkpoint_every=0, eval_every=0, eval_episodes=0,
                             progress=False, env_overrides={"max_episode_seconds": 40})
    summary = run_training(settings)[0]
    episodes = json.loads((tmp_path / "run" / "stage1" / "episodes.json").read_text())["episodes"]
    assert summary["presearch_skipped"] == sum(e["presearch_skipped"] for e in episodes) > 0


def test_an_episode_limit_too_short_to_act_in_is_a_clear_error():
    env = make_training_env(2.0, seed=0, env_kwargs={"max_episode_seconds": 1, "start": (80.0, -40.0)})
    with pytest.raises(ValueError, match="episodes in a row ended in the zigzag pre-search"):
        env.reset()
