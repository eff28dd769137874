"""benchmarks/zoo_memory_tasks.py writes the RL Zoo's benchmark.md columns, one row per (algo, env) over its seeds."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from benchmarks.zoo_memory_tasks import (
    BUDGETS,
    COLUMNS,
    has_section,
    markdown_table,
    table_rows,
    train_command,
    write_zoo_ppo_lstm_conf,
)


def run(algo: str, seed: int, rewards: list[float]) -> dict:
    return {"algo": algo, "env_id": "PendulumNoVel-v1", "seed": seed, "episode_rewards": rewards,
            "episode_lengths": [200] * len(rewards), "n_timesteps": 20000, "train_wall_s": 60.0 + seed,
            "cpu": "AMD EPYC (avx512_bf16)"}


def test_the_table_has_the_zoo_columns_and_pools_the_seeds_episodes() -> None:
    records = [run("ppo_lstm", 0, [-300.0, -100.0]), run("rtd3", 1, [-200.0, -200.0]), run("rtd3", 0, [-120.0, -120.0])]
    rows = table_rows(records)
    assert [row["algo"] for row in rows] == ["rtd3", "ppo_lstm"]  # tasks and algos in the benchmark's order
    rtd3 = rows[0]
    assert rtd3["mean_reward"] == pytest.approx(-160.0) and rtd3["std_reward"] == pytest.approx(40.0)
    assert rtd3["seeds"] == [0, 1] and rtd3["seed_means"] == [-120.0, -200.0]
    assert rtd3["eval_episodes"] == 4 and rtd3["eval_timesteps"] == 800 and rtd3["n_timesteps"] == 20000
    header, rule, first, second = markdown_table(rows).splitlines()
    assert header.split("|")[1:1 + len(COLUMNS)] == list(COLUMNS)
    assert COLUMNS == ("algo", "env_id", "mean_reward", "std_reward", "n_timesteps", "eval_timesteps", "eval_episodes")
    assert first.split("|")[1:8] == ["rtd3", "PendulumNoVel-v1", "-160.0", "40.0", "20000", "800", "4"]
    assert second.split("|")[3] == "-200.0"


def test_each_algo_runs_on_the_tasks_its_zoo_config_has_a_section_for() -> None:
    assert has_section("rtd3", "PendulumNoVel-v1") and has_section("rtd3", "MountainCarContinuousNoVel-v0")
    assert has_section("rdpg", "PendulumNoVel-v1") and not has_section("rdpg", "MountainCarContinuousNoVel-v0")
    assert has_section("rtd3", "LunarLanderContinuousNoVel-v3")
    assert not has_section("rdpg", "LunarLanderContinuousNoVel-v3")
    assert has_section("ppo_lstm", "MountainCarContinuousNoVel-v0")  # the Zoo's own hyperparameters


def test_ppo_lstm_on_lunar_lander_trains_on_the_zoos_section_of_its_older_id(tmp_path: Path) -> None:
    """The Zoo publishes ppo_lstm on LunarLanderContinuousNoVel-v2 only; the run names the v3 id it registers."""
    import rl_zoo3

    write_zoo_ppo_lstm_conf("LunarLanderContinuousNoVel-v3", tmp_path)
    written = yaml.safe_load((tmp_path / "ppo_lstm.yml").read_text())
    shipped = yaml.safe_load((Path(rl_zoo3.__file__).parent / "hyperparams" / "ppo_lstm.yml").read_text())
    assert written == {"LunarLanderContinuousNoVel-v3": shipped["LunarLanderContinuousNoVel-v2"]}
    command = train_command("ppo_lstm", "LunarLanderContinuousNoVel-v3", 0, tmp_path)
    assert command[command.index("-conf") + 1] == str(tmp_path / "ppo_lstm.yml")
    assert command[command.index("-n") + 1] == str(BUDGETS[("ppo_lstm", "LunarLanderContinuousNoVel-v3")])
    assert "-conf" not in train_command("ppo_lstm", "PendulumNoVel-v1", 0, tmp_path)  # the Zoo has that id
