"""The rl-zoo3 entry point trains with the shipped configs, rtd3 and rdpg added to rl-zoo3's ALGOS."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("rl_zoo3", reason="the rl-zoo3 entry point needs the [zoo] extra")

TINY = ["-n", "150", "--seed", "0", "--eval-freq", "-1", "--num-threads", "1", "-params", "buffer_size:5000",
        "learning_starts:50"]


def zoo(tmp_path: Path, *args: str, module: bool = True) -> subprocess.CompletedProcess:
    entry = ["-m", "sb3_plume.zoo"] if module else ["-m", "sb3_plume", "zoo"]
    cmd = [sys.executable, *entry, "train", *args, "-f", str(tmp_path / "logs")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done


def test_register_algorithms() -> None:
    from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3
    from sb3_plume.zoo import register_algorithms, zoo_arguments

    algos = register_algorithms()
    assert algos["rtd3"] is RecurrentTD3 and algos["rdpg"] is RDPG and "td3" in algos
    args = zoo_arguments("train", ["--algo", "rtd3"])
    assert args[args.index("--env") + 1] == "sb3_plume/PlumeTracking-v0"
    assert args[args.index("--gym-packages") + 1] == "sb3_plume"
    assert args[args.index("--conf-file") + 1].endswith("zoo_configs/rtd3.yml")


def test_zoo_trains_td3(tmp_path: Path) -> None:
    zoo(tmp_path, "--algo", "td3", *TINY, "batch_size:16", "policy_kwargs:dict(net_arch=[16])", module=False)
    assert list((tmp_path / "logs" / "td3").glob("sb3_plume-PlumeTracking-v0_1/sb3_plume-PlumeTracking-v0.zip"))


def test_zoo_batches_several_plume_envs(tmp_path: Path) -> None:
    zoo(tmp_path, "--algo", "rtd3", *TINY, "batch_size:2", "n_envs:3", "train_freq:5", "gradient_steps_per_episode:1.0",
        "policy_kwargs:dict(net_arch=[16], features_dim=16, rnn_hidden_size=16)")
    run = tmp_path / "logs" / "rtd3" / "sb3_plume-PlumeTracking-v0_1"
    assert (run / "sb3_plume-PlumeTracking-v0.zip").is_file()
    # One VecMonitor file for the batched env, not one Monitor file per DummyVecEnv member.
    assert (run / "batched.monitor.csv").is_file() and not list(run.glob("0.monitor.csv"))


def test_zoo_trains_rtd3(tmp_path: Path) -> None:
    zoo(tmp_path, "--algo", "rtd3", *TINY, "batch_size:2",
        "policy_kwargs:dict(net_arch=[16], features_dim=16, rnn_hidden_size=16)")
    assert list((tmp_path / "logs" / "rtd3").glob("sb3_plume-PlumeTracking-v0_1/sb3_plume-PlumeTracking-v0.zip"))


def test_search_space_sampler_for_rl_zoo3_optimize() -> None:
    import optuna
    from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER

    from sb3_plume.zoo import register_algorithms

    register_algorithms()
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0))
    trial = study.ask()
    params = HYPERPARAMS_SAMPLER["rtd3"](trial, 1, 1, {})
    assert 1e-4 <= params["learning_rate"] <= 3e-3 and params["batch_size"] in (32, 64, 128)
    assert params == trial.params  # sampled names are the config's keys, as `--trial-id` reads them back
    assert HYPERPARAMS_CONVERTER["rtd3"](trial.params) == params


@pytest.mark.slow
def test_zoo_optimizes_rtd3_into_a_journal(tmp_path: Path) -> None:
    import optuna

    journal = tmp_path / "logs" / "optuna.log"
    zoo(tmp_path, "--algo", "rtd3", "--optimize", "--n-trials", "2", "--n-jobs", "1", "--sampler", "random",
        "--pruner", "none", "--n-evaluations", "1", "--eval-episodes", "1", "--storage", str(journal),
        "--study-name", "rtd3_zoo", *TINY, "n_envs:1")
    storage = optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(journal)))
    trials = optuna.load_study(study_name="rtd3_zoo", storage=storage).trials
    assert len(trials) == 2 and "sequence_length" in trials[0].params


def test_an_env_missing_from_the_config_is_one_line_naming_the_env_the_file_and_the_flag(tmp_path: Path) -> None:
    cmd = [sys.executable, "-m", "sb3_plume.zoo", "train", "--algo", "rtd3", "--env", "CartPoleNoVel-v1", "-n", "10",
           "-f", str(tmp_path / "logs")]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    line = done.stderr.strip()
    assert "\n" not in line and "CartPoleNoVel-v1" in line and "rtd3.yml" in line and "-conf FILE" in line


def test_a_config_that_extends_another_trains_through_rl_zoo3(tmp_path: Path) -> None:
    """rl-zoo3 reads a section's defaults: as sb3_plume train does (the residual recipe extends the end-to-end one)."""
    from sb3_plume.experiments.settings import CONFIG_DIR

    zoo(tmp_path, "--algo", "rtd3", "--conf-file", str(CONFIG_DIR / "rtd3_residual.yml"), *TINY)
    saved = next((tmp_path / "logs" / "rtd3").glob("*/*/config.yml")).read_text()
    assert "monte_carlo_weight" in saved and "critic_warmup_steps" in saved and "defaults" not in saved


def test_zoo_trains_and_replays_rtd3_on_the_zoo_memory_task_from_the_shipped_config(tmp_path: Path) -> None:
    """zoo_configs/rtd3.yml has PendulumNoVel-v1 (the Zoo's velocity-masked Pendulum): train, then enjoy."""
    zoo(tmp_path, "--algo", "rtd3", "--env", "PendulumNoVel-v1", "-n", "400", "--seed", "0", "--eval-freq", "-1",
        "--num-threads", "1", "-params", "learning_starts:200")
    run = tmp_path / "logs" / "rtd3" / "PendulumNoVel-v1_1"
    assert (run / "PendulumNoVel-v1.zip").is_file()
    saved = (run / "PendulumNoVel-v1" / "config.yml").read_text()
    assert "sequence_length" in saved and "ornstein" not in saved
    cmd = [sys.executable, "-m", "sb3_plume.zoo", "enjoy", "--algo", "rtd3", "--env", "PendulumNoVel-v1", "-f",
           str(tmp_path / "logs"), "--exp-id", "1", "-n", "50", "--no-render", "--deterministic"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
