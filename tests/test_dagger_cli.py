"""``sb3_plume dagger``: the shipped agent's recipe from the command line, at a tiny budget."""

from __future__ import annotations

import argparse
import json
import shlex

import pytest

from sb3_plume.cli.dagger import SHIPPED_RECIPE, SHIPPED_TEACHER_KWARGS, add_arguments
from sb3_plume.cli.main import main

W = "sb3_plume.envs.wrappers."
TINY = ["--iterations", "0", "--episodes", "2", "--steps", "2", "--batch-size", "2", "--max-episode-seconds", "12",
        "--seed", "3"]


def test_defaults_are_the_shipped_recipe_and_the_record_replays_it_from_any_folder(tmp_path, monkeypatch):
    from sb3_plume.experiments.training import parameters_digest
    from sb3_plume.recurrent_td3 import RecurrentTD3

    monkeypatch.chdir(tmp_path)  # no zoo_configs/ here: the packaged copy of the recipe's config is used
    assert main(["dagger", "--out", "first", *TINY]) == 0
    record = json.loads((tmp_path / "first" / "dagger.json").read_text())
    assert record["method"] == SHIPPED_RECIPE["method"]
    assert record["expert_kwargs"] == json.loads(SHIPPED_TEACHER_KWARGS)
    assert record["exit_weight"] == {"weight": 10.0, "window": 30}
    episodes = record["env_kwargs"]["episodes"]
    assert episodes["zeta_range"] == [2.0, 7.0] and episodes["random_source"] is True
    assert record["env_wrapper"] == [{W + "ObservePosition": {}}, {W + "LogDelta": {"delta_max": 400}}]
    assert record["env_kwargs"]["max_episode_seconds"] == 12.0  # the option given beats the recipe's 400 s
    # The recorded command spells out every option, so it replays the job even if the defaults change.
    words = shlex.split(record["command"])
    assert words[:2] == ["sb3_plume", "dagger"]
    dagger_parser = argparse.ArgumentParser()
    add_arguments(dagger_parser, SHIPPED_RECIPE)
    replayed = dagger_parser.parse_args(words[2:])
    for action in (a for a in dagger_parser._actions if a.option_strings and a.dest != "help"):
        value = getattr(replayed, action.dest)  # every option that holds a value is written out
        if value is None or value is False:
            continue
        assert any(flag in words for flag in action.option_strings), action.dest
    assert "--no-random-source" not in words and "--exit-window" in words
    words[words.index("--out") + 1] = "again"
    assert main(words[1:]) == 0
    first, again = (RecurrentTD3.load(tmp_path / name / "model.zip") for name in ("first", "again"))
    assert parameters_digest(first) == parameters_digest(again)
    assert first.env_stack == {"env_wrapper": record["env_wrapper"], "env_kwargs": {}}


def test_the_recipes_are_read_from_the_config_file():
    """``sb3_plume dagger``'s defaults are the ``dagger: shipped`` section of zoo_configs/rtd3_dagger.yml."""
    import yaml

    from sb3_plume.cli.dagger import RECIPE_FILE, load_recipe

    shipped = yaml.safe_load(RECIPE_FILE.read_text())["dagger"]["shipped"]
    assert SHIPPED_RECIPE["iterations"] == shipped["iterations"] == 8
    assert json.loads(SHIPPED_TEACHER_KWARGS) == shipped["expert_kwargs"]
    with pytest.raises(ValueError, match="no dagger recipe 'nope'"):
        load_recipe("nope")


def test_another_teacher_gets_its_own_defaults_not_surge_casts(tmp_path):
    assert main(["dagger", "--out", str(tmp_path), "--method", "moth", *TINY]) == 0
    record = json.loads((tmp_path / "dagger.json").read_text())
    assert record["method"] == "moth" and record["expert_kwargs"] == {}
    assert "--expert-kwargs" not in shlex.split(record["command"])


def test_an_out_that_is_a_file_is_refused_before_training(tmp_path, capsys):
    (tmp_path / "taken").write_text("")
    assert main(["dagger", "--out", str(tmp_path / "taken"), *TINY]) == 2
    assert "is a file" in capsys.readouterr().err


@pytest.mark.parametrize(("args", "message"), [
    (["--exit-weight", "0"], "--exit-weight 0.0: must be a positive weight"),
    (["--zeta-range", "2", "11"], "zeta_range"),
    (["--init", "missing.zip"], "--init missing.zip: needs a saved RecurrentTD3 model file"),
    (["--expert-kwargs", '{"wall": 3}'], "unexpected keyword argument 'wall'"),
])
def test_bad_input_is_one_line_naming_the_value(tmp_path, capsys, args, message):
    assert main(["dagger", "--out", str(tmp_path), *TINY, *args]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.startswith("sb3_plume dagger: error:")
    assert not (tmp_path / "model.zip").exists()
