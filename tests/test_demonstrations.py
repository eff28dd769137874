"""Demonstrations from hand-coded navigators, and the ``demonstrations`` key of a training config."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_train_cli import small_config

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.imitation.demonstrations import DemonstrationSettings, collect_demonstrations

ENV = {"zeta": 2.0, "detection_reward": 0.1, "max_episode_seconds": 200}


def test_collected_episodes_are_the_agents_view_of_the_navigator():
    demos, stats = collect_demonstrations("surge-cast", 4, seed=3, env_kwargs=ENV)
    assert stats["episodes"] == stats["kept"] == 4 and stats["transitions"] == sum(len(d.actions) for d in demos)
    for demo in demos:
        steps = len(demo.actions)
        assert demo.observations.shape == (steps + 1, 5) and demo.actions.shape == (steps, 1)
        assert np.all(np.abs(demo.actions) <= 1) and demo.terminated and not demo.truncated
        # Every reward is one of eq. 4's (with the config's detection reward), and only the last is +-100.
        early = demo.rewards[:-1]
        assert np.all(np.isclose(early, 0.0) | np.isclose(early, 0.1)) and abs(demo.rewards[-1]) == 100.0
    found = sum(d.rewards[-1] == 100.0 for d in demos)
    assert found == stats["successes"] >= 3  # surge-cast finds a laminar plume's source nearly always
    again, _ = collect_demonstrations("surge-cast", 4, seed=3, env_kwargs=ENV)
    assert all(np.array_equal(a.observations, b.observations) for a, b in zip(demos, again, strict=True))
    other, _ = collect_demonstrations("surge-cast", 4, seed=4, env_kwargs=ENV)
    assert not np.array_equal(demos[0].observations, other[0].observations)


def test_successes_only_drops_the_failures():
    demos, stats = collect_demonstrations("zigzag", 3, seed=0, env_kwargs={**ENV, "max_episode_seconds": 30},
                                          successes_only=True)
    assert stats["kept"] == stats["successes"] == len(demos)


@pytest.mark.parametrize("value, match", [
    ({"method": "rtd3"}, "demonstrations method='rtd3'; choose one of"),
    ({"episodes": -1}, "demonstrations episodes=-1 must be an integer in"),
    ({"episode": 10}, "unknown demonstrations keys"),
    ("surge-cast", "must be a mapping"),
])
def test_bad_demonstration_settings_are_refused(value, match):
    with pytest.raises(ValueError, match=match):
        DemonstrationSettings.from_config(value)


def test_configs_check_the_demonstrations_key(tmp_path: Path):
    bad = small_config("rtd3", tmp_path, demonstrations={"method": "teleport"})
    with pytest.raises(ValueError, match="demonstrations method='teleport'"):
        load_hyperparams(bad, "rtd3")
    td3 = small_config("td3", tmp_path, demonstrations={"method": "surge-cast"})
    with pytest.raises(ValueError, match="unknown key 'demonstrations' for algorithm 'td3'"):
        load_hyperparams(td3, "td3")


def test_a_stage_collects_and_pretrains_on_its_demonstrations(tmp_path: Path):
    from sb3_plume.experiments.curriculum import run_training
    from sb3_plume.experiments.settings import TrainSettings

    config = small_config("rtd3", tmp_path, demonstration_fraction=0.5, bc_weight=0.4,
                          demonstrations={"method": "surge-cast", "episodes": 5, "pretrain_steps": 3})
    settings = TrainSettings(algo="rtd3", stage="1", config=config, episodes=3, output=tmp_path / "run",
                             eval_episodes=0, progress=False)
    run_training(settings)
    summary = json.loads((tmp_path / "run" / "stage1" / "summary.json").read_text())
    demos = summary["demonstrations"]
    assert demos["episodes"] == demos["kept"] == 5 and demos["method"] == "surge-cast" and demos["pretrain_steps"] == 3
    assert yaml.safe_load(config.read_text())[PLUME_TRACKING_ID]["demonstrations"]["episodes"] == 5
