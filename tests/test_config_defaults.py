"""Configs compose: a section's ``defaults:`` names the config it extends, and its own keys override that one's."""

from __future__ import annotations

import pytest
import yaml

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.settings import CONFIG_DIR, load_hyperparams


def write(path, section):
    path.write_text(yaml.safe_dump({PLUME_TRACKING_ID: section}))
    return path


def test_a_section_overrides_the_config_it_extends_and_merges_env_kwargs_field_by_field(tmp_path):
    base = load_hyperparams(CONFIG_DIR / "rtd3_asymmetric_position.yml", "rtd3")
    (tmp_path / "base.yml").write_text((CONFIG_DIR / "rtd3_asymmetric_position.yml").read_text())
    child = write(tmp_path / "child.yml", {
        "defaults": "base.yml", "gamma": 0.99, "env_wrapper": ["sb3_plume.envs.wrappers.PrivilegedState",
                                                                "sb3_plume.envs.wrappers.ObservePosition"],
        "env_kwargs": {"max_episode_seconds": 400, "episodes": {"zeta_range": [2, 6]}}})
    hyperparams = load_hyperparams(child, "rtd3")
    assert "defaults" not in hyperparams
    assert hyperparams["gamma"] == 0.99 and hyperparams["batch_size"] == base["batch_size"]
    assert hyperparams["env_wrapper"][0] == "sb3_plume.envs.wrappers.PrivilegedState"  # a list is replaced whole
    # env_kwargs and its config groups merge: the base's random sources stay beside the child's zeta range.
    assert hyperparams["env_kwargs"] == {**base["env_kwargs"], "max_episode_seconds": 400,
                                         "episodes": {"random_source": True, "zeta_range": [2, 6]}}
    assert hyperparams["curriculum"] == base["curriculum"]


def test_a_cycle_or_a_missing_base_is_named(tmp_path):
    write(tmp_path / "a.yml", {"defaults": "b.yml", "policy": "MlpLstmPolicy"})
    write(tmp_path / "b.yml", {"defaults": "a.yml", "policy": "MlpLstmPolicy"})
    with pytest.raises(ValueError, match=r"makes a cycle \(a.yml -> b.yml -> a.yml\)"):
        load_hyperparams(tmp_path / "a.yml", "rtd3")
    write(tmp_path / "c.yml", {"defaults": "nowhere.yml", "policy": "MlpLstmPolicy"})
    with pytest.raises(FileNotFoundError, match="nowhere.yml"):
        load_hyperparams(tmp_path / "c.yml", "rtd3")


def test_the_residual_recipe_is_the_end_to_end_recipe_with_its_own_changes():
    """zoo_configs/rtd3_residual.yml extends rtd3_asymmetric_position.yml; what it resolves to is the recipe the shipped
    agent was trained with (its settings as the experiment config that trained it spelt them out)."""
    recipe = load_hyperparams(CONFIG_DIR / "rtd3_residual.yml", "rtd3")
    end_to_end = load_hyperparams(CONFIG_DIR / "rtd3_asymmetric_position.yml", "rtd3")
    changed = {key for key in recipe if recipe[key] != end_to_end.get(key)}
    assert changed == {"policy_kwargs", "env_kwargs", "env_wrapper", "gamma", "monte_carlo_weight",
                       "actor_regularization", "critic_warmup_steps", "curriculum"}
    assert recipe["env_kwargs"] == {"zeta": 2.0, "max_episode_seconds": 400, "timeout_is_terminal": True,
                                    "detection_reward": 0.1, "zigzag_presearch": False,
                                    "episodes": {"random_source": True, "zeta_range": [2, 6],
                                                 "wind_angle_range": [-20, 20]}}
    assert (recipe["gamma"], recipe["monte_carlo_weight"], recipe["actor_regularization"],
            recipe["critic_warmup_steps"]) == (0.99, 0.5, 1.0, 2000)
    assert (recipe["batch_size"], recipe["sequence_length"], recipe["burn_in"], recipe["learning_rate"]) == \
        (64, 48, 16, 1e-3)


@pytest.mark.parametrize(("shipped", "recorded"), [
    ("rtd3_wind_frame.yml", "rtd3_wind_frame_full_circle.yml"),
    ("rtd3_wind_frame_search.yml", "rtd3_wind_frame_own_search_from_tracker.yml"),
])
def test_the_wind_frame_recipe_resolves_to_the_settings_its_runs_recorded(shipped, recorded):
    """The two parts of the default rtd3 agent's recipe are, resolved, the research configs its runs name."""
    research = CONFIG_DIR.parent.parent / "research" / "configs" / recorded
    if not research.is_file():
        pytest.skip("the research record is not installed with the wheel")
    assert load_hyperparams(CONFIG_DIR / shipped, "rtd3") == load_hyperparams(research, "rtd3")


def test_the_search_part_changes_the_task_not_the_tracker_networks():
    tracker = load_hyperparams(CONFIG_DIR / "rtd3_wind_frame.yml", "rtd3")
    search = load_hyperparams(CONFIG_DIR / "rtd3_wind_frame_search.yml", "rtd3")
    assert search["policy_kwargs"] == tracker["policy_kwargs"]
    assert search["env_wrapper"][:2] == tracker["env_wrapper"]  # the same observation: --init-from accepts it
    assert search["env_kwargs"]["zigzag_presearch"] is False and tracker["env_kwargs"].get("zigzag_presearch") is None
    assert search["env_kwargs"]["episodes"] == {"random_source": True, "wind_angle_range": [-180, 180],
                                                "zeta_range": [2, 6]}
