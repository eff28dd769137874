"""Smoke tests of ``sb3_plume train`` through a subprocess, at a tiny budget."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.settings import CONFIG_DIR

#: Shrinks of the shipped configs for tests: small buffers, batches and networks (imported by the other
#: training tests).
SMALL = {
    "td3": {"buffer_size": 20_000, "batch_size": 64, "policy_kwargs": "dict(net_arch=[16])"},
    # One env, one update per episode: the exact-resume tests need it (the batched path has its own tests).
    "rtd3": {"buffer_size": 20_000, "batch_size": 4, "n_envs": 1, "train_freq": [1, "episode"],
             "gradient_steps_per_episode": None,
             "policy_kwargs": "dict(net_arch=[16], features_dim=16, rnn_hidden_size=16)"},
    "rdpg": {"buffer_size": 20_000, "batch_size": 4,
             "policy_kwargs": "dict(net_arch=[16], features_dim=16, rnn_hidden_size=16)"},
    "ppo_lstm": {"n_steps": 256, "batch_size": 64, "n_epochs": 1,
                 "policy_kwargs": "dict(net_arch=dict(pi=[16], vf=[16]), lstm_hidden_size=16)"},
}


def small_config(algo: str, folder: Path, **overrides) -> Path:
    """The shipped ``zoo_configs/<algo>.yml`` shrunk for tests, written to ``folder/<algo>.yml``."""
    data = yaml.safe_load((CONFIG_DIR / f"{algo}.yml").read_text())
    data[PLUME_TRACKING_ID].update(SMALL[algo], **overrides)
    path = folder / f"{algo}.yml"
    path.write_text(yaml.safe_dump(data))
    return path


ENV = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


def train(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "sb3_plume", "train", "--no-progress", *args]
    done = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=300)
    if check and done.returncode != 0:
        raise AssertionError(f"{cmd} failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    return done


def scalar_tags(folder: Path) -> set[str]:
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    tags: set[str] = set()
    for events in folder.rglob("events.out.tfevents.*"):
        acc = EventAccumulator(str(events.parent))
        acc.Reload()
        tags |= set(acc.Tags()["scalars"])
    return tags


def test_stage_1_then_stage_2(tmp_path: Path) -> None:
    config, out = small_config("td3", tmp_path), tmp_path / "run"
    common = ["--algo", "td3", "--config", str(config), "--output", str(out), "--episodes", "8",
              "--checkpoint-every", "3", "--eval-every", "4", "--eval-episodes", "1", "--seed", "1"]
    first = train("--stage", "1", *common)
    assert "stage 1 (zeta=2, td3): 8 episodes" in first.stdout
    one = json.loads((out / "stage1" / "summary.json").read_text())
    assert one["episodes"] == 8 and one["zeta"] == 2.0 and one["total_episodes"] == 8
    assert {"success_rate", "mean_search_time", "wall_seconds"} <= set(one)
    assert (out / "stage1" / "model.zip").is_file() and (out / "run.json").is_file()
    assert not (out / "stage1" / "checkpoints").exists()  # removed once the stage is finished
    assert len(json.loads((out / "stage1" / "episodes.json").read_text())["episodes"]) == 8

    train("--stage", "2", *common)
    two = json.loads((out / "stage2" / "summary.json").read_text())
    assert two["zeta"] == 3.0 and two["episodes"] == 8
    assert two["initialized_from"].endswith("stage1/model.zip")
    assert two["initial_parameters"] == one["final_parameters"]  # stage 2 started from stage 1's weights
    assert two["total_episodes"] == 16 and two["timesteps"] > one["timesteps"]  # counters continue

    tags = scalar_tags(out / "tensorboard")
    expected = {"rollout/ep_rew_mean", "rollout/success_rate", "rollout/mean_search_time", "train/actor_loss",
                "train/critic_loss", "curriculum/zeta", "curriculum/stage", "eval/success_rate",
                "eval/mean_search_time"}
    assert expected <= tags, expected - tags

    # A finished stage is not overwritten; --resume skips it.
    again = train("--stage", "2", *common, check=False)
    assert again.returncode == 2 and "already trained" in again.stderr
    assert train("--stage", "2", *common, "--resume").returncode == 0


def test_stage_needs_previous_model(tmp_path: Path) -> None:
    done = train("--algo", "td3", "--stage", "3", "--config", str(small_config("td3", tmp_path)),
                 "--output", str(tmp_path / "run"), "--episodes", "2", check=False)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "stage 3 starts from stage 2's model" in done.stderr


def cli(capsys, *args: str) -> tuple[int, str]:
    """Run the command in this process (fast) and return (exit code, stderr)."""
    from sb3_plume.cli.main import main

    code = main(["train", "--no-progress", *args])
    return code, capsys.readouterr().err


@pytest.mark.parametrize(("change", "message"), [
    ({"learning_rat": 1e-3}, "unknown key 'learning_rat' for algorithm 'td3'; accepted: "),
    ({"n_epochs": 8}, "unknown key 'n_epochs'"),  # a PPO key in a TD3 file
])
def test_config_with_unknown_key_fails(tmp_path: Path, capsys, change: dict, message: str) -> None:
    code, err = cli(capsys, "--algo", "td3", "--stage", "1", "--config", str(small_config("td3", tmp_path, **change)),
                    "--output", str(tmp_path / "run"), "--episodes", "2")
    assert code == 2 and message in err and "batch_size" in err
    assert len(err.strip().splitlines()) == 1


def test_number_that_yaml_reads_as_a_string_fails_naming_the_fix(tmp_path: Path, capsys) -> None:
    config = small_config("td3", tmp_path, learning_rate="3e-4")  # what `learning_rate: 3e-4` loads as
    code, err = cli(capsys, "--algo", "td3", "--stage", "1", "--config", str(config),
                    "--output", str(tmp_path / "run"), "--episodes", "2")
    assert code == 2 and "learning_rate: '3e-4' is read by YAML as a string" in err and "write 0.0003" in err


def test_unknown_algorithm_or_env_fails(tmp_path: Path, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli(capsys, "--algo", "sac", "--stage", "1")
    assert exit_info.value.code == 2 and "invalid choice: 'sac'" in capsys.readouterr().err
    bad = tmp_path / "bad.yml"
    bad.write_text(yaml.safe_dump({"Pendulum-v1": {"policy": "MlpPolicy"}}))
    code, err = cli(capsys, "--algo", "td3", "--config", str(bad), "--output", str(tmp_path / "run"))
    assert code == 2 and f"no section for env {PLUME_TRACKING_ID!r}" in err


def test_shipped_configs_are_valid() -> None:
    from sb3_plume.experiments.settings import ALGORITHMS, CONFIG_DIR, load_hyperparams

    for algo in ALGORITHMS:
        hp = load_hyperparams(CONFIG_DIR / f"{algo}.yml", algo)
        assert hp["gamma"] == 0.9
        if algo != "ppo_lstm":
            assert hp["noise_std"] == pytest.approx(10 / 90, abs=1e-3) and hp["tau"] == 0.01
    # Every shipped config loads for the algorithm it is named after (the research configs, research/configs/,
    # ran at commit b64228b).
    for path in sorted(CONFIG_DIR.glob("*.yml")):
        algo = next(a for a in sorted(ALGORITHMS, key=len, reverse=True) if path.stem.startswith(a))
        assert load_hyperparams(path, algo)["policy"]


@pytest.mark.parametrize("algo", ["rtd3", "rdpg", "ppo_lstm"])
def test_every_algorithm_trains_a_tiny_stage(tmp_path: Path, algo: str) -> None:
    from sb3_plume.experiments.curriculum import run_training
    from sb3_plume.experiments.settings import TrainSettings

    settings = TrainSettings(algo=algo, stage="1", config=small_config(algo, tmp_path), episodes=3,
                             output=tmp_path / "run", eval_episodes=1, progress=False)
    summary = run_training(settings)[0]
    assert summary["episodes"] == 3 and (tmp_path / "run" / "stage1" / "model.zip").is_file()


def test_env_kwarg_overrides_the_config_for_this_call(tmp_path: Path) -> None:
    config, out = small_config("td3", tmp_path), tmp_path / "run"
    train("--algo", "td3", "--config", str(config), "--output", str(out), "--episodes", "3", "--stage", "1",
          "--eval-episodes", "0", "--env-kwarg", "max_episode_seconds=30", "--env-kwarg", "detection_reward=0.5")
    summary = json.loads((out / "stage1" / "summary.json").read_text())
    assert summary["env_kwargs"]["max_episode_seconds"] == 30 and summary["env_kwargs"]["detection_reward"] == 0.5
    episodes = json.loads((out / "stage1" / "episodes.json").read_text())["episodes"]
    assert all(e["time"] <= 30 + 1e-6 for e in episodes)
    bad = train("--algo", "td3", "--config", str(config), "--output", str(tmp_path / "bad"), "--stage", "1",
                "--env-kwarg", "max_episode_secs=30", check=False)
    assert bad.returncode == 2 and "unknown keyword(s): max_episode_secs" in bad.stderr
    assert "Traceback" not in bad.stderr
    moved = train("--algo", "td3", "--config", str(config), "--output", str(tmp_path / "moved"), "--stage", "1",
                  "--env-kwarg", "random_source=true", check=False)
    assert moved.returncode == 2 and "random_source (a field of episodes=" in moved.stderr


def test_init_from_fine_tunes_saved_weights_in_a_new_run(tmp_path: Path) -> None:
    config, out = small_config("td3", tmp_path), tmp_path / "run"
    common = ["--algo", "td3", "--config", str(config), "--episodes", "3", "--eval-episodes", "0"]
    train("--stage", "1", "--output", str(out), *common)
    first = json.loads((out / "stage1" / "summary.json").read_text())
    # Stage 3 of another folder starts from stage 1's weights, with randomized conditions: no stage 2 needed.
    tuned = tmp_path / "tuned"
    train("--stage", "3", "--output", str(tuned), "--init-from", str(out / "stage1" / "model.zip"), *common,
          "--env-kwarg", "episodes.zeta_range=[2, 6]", "--env-kwarg", "episodes.wind_angle_range=[-45, 45]")
    summary = json.loads((tuned / "stage3" / "summary.json").read_text())
    assert summary["initial_parameters"] == first["final_parameters"]
    assert summary["initialized_from"].endswith("stage1/model.zip")
    assert summary["env_kwargs"]["episodes"]["zeta_range"] == [2, 6]

    missing = train("--stage", "1", "--output", str(tmp_path / "x"), "--init-from", str(tmp_path / "nope.zip"),
                    *common, check=False)
    assert missing.returncode == 2 and "nope.zip" in missing.stderr and "Traceback" not in missing.stderr
    (tmp_path / "wider").mkdir()
    wider = small_config("td3", tmp_path / "wider", policy_kwargs="dict(net_arch=[32])")
    mismatch = train("--stage", "1", "--output", str(tmp_path / "y"), "--algo", "td3", "--config", str(wider),
                     "--episodes", "3", "--eval-episodes", "0", "--init-from", str(out / "stage1" / "model.zip"),
                     check=False)
    assert mismatch.returncode == 2 and "does not fit the networks" in mismatch.stderr
    assert "Traceback" not in mismatch.stderr


def test_init_from_an_agent_of_another_observation_names_the_shapes(tmp_path: Path) -> None:
    # The shipped rtd3_dagger_plume reads the position (7 values); the plain config's env gives 5.
    config = small_config("rtd3", tmp_path)
    proc = train("--algo", "rtd3", "--config", str(config), "--stage", "1", "--episodes", "2", "--eval-episodes", "0",
                 "--output", str(tmp_path / "run"), "--init-from", "pretrained:rtd3_dagger_plume", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "observations have shape (7,), this config's env (5,)" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) <= 2  # usage line and the error, not a list of tensors
    # The same from a saved model .zip trained with the position.
    (tmp_path / "position").mkdir()
    with_position = small_config("td3", tmp_path / "position", env_wrapper=["sb3_plume.envs.wrappers.ObservePosition"])
    train("--algo", "td3", "--config", str(with_position), "--stage", "1", "--episodes", "2", "--eval-episodes", "0",
          "--output", str(tmp_path / "pos_run"))
    proc = train("--algo", "td3", "--config", str(small_config("td3", tmp_path)), "--stage", "1", "--episodes", "2",
                 "--eval-episodes", "0", "--output", str(tmp_path / "run2"),
                 "--init-from", str(tmp_path / "pos_run" / "stage1" / "model.zip"), check=False)
    assert proc.returncode == 2 and "observations have shape (7,), this config's env (5,)" in proc.stderr
    assert "Traceback" not in proc.stderr
    # Same size, another meaning: the shipped agent reads delta on a log scale (its manifest says so).
    (tmp_path / "linear").mkdir()
    linear = small_config("rtd3", tmp_path / "linear", env_wrapper=["sb3_plume.envs.wrappers.ObservePosition"])
    proc = train("--algo", "rtd3", "--config", str(linear), "--stage", "1", "--episodes", "2", "--eval-episodes", "0",
                 "--output", str(tmp_path / "run3"), "--init-from", "pretrained:rtd3_dagger_plume", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "it was trained with the wrappers [{'sb3_plume.envs.wrappers.ObservePosition': {}}, " \
           "{'sb3_plume.envs.wrappers.LogDelta': {'delta_max': 400}}]" in proc.stderr, proc.stderr


def test_init_from_may_change_the_task_but_not_the_observation(tmp_path: Path) -> None:
    # A tracker trained after the env's zigzag pre-search is fine-tuned to search itself: the wrappers (what the
    # observation means) match, the env keywords (the task) differ on purpose.
    config = small_config("td3", tmp_path, env_wrapper=["sb3_plume.envs.wrappers.ObservePosition"])
    common = ["--algo", "td3", "--config", str(config), "--stage", "1", "--episodes", "2", "--eval-episodes", "0"]
    train(*common, "--output", str(tmp_path / "tracker"))
    tuned = train(*common, "--output", str(tmp_path / "searcher"), "--env-kwarg", "zigzag_presearch=false",
                  "--init-from", str(tmp_path / "tracker" / "stage1" / "model.zip"))
    assert tuned.returncode == 0
    summary = json.loads((tmp_path / "searcher" / "stage1" / "summary.json").read_text())
    assert summary["env_kwargs"]["zigzag_presearch"] is False


def test_snapshots_are_kept_after_the_stage_and_load(tmp_path: Path) -> None:
    from stable_baselines3 import TD3

    config, out = small_config("td3", tmp_path), tmp_path / "run"
    train("--algo", "td3", "--config", str(config), "--output", str(out), "--episodes", "7", "--stage", "1",
          "--eval-episodes", "0", "--snapshot-every", "3", "--env-kwarg", "max_episode_seconds=30")
    snapshots = sorted((out / "stage1" / "snapshots").glob("*.zip"))
    # Every 3 episodes before the stage's end; the final model stays stage1/model.zip.
    assert [p.name for p in snapshots] == ["ep0000003.zip", "ep0000006.zip"]
    assert not (out / "stage1" / "checkpoints").exists()
    model = TD3.load(snapshots[-1], device="cpu")
    action, _ = model.predict(model.observation_space.sample(), deterministic=True)
    assert model.action_space.contains(action)
    bad = train("--algo", "td3", "--config", str(config), "--output", str(tmp_path / "bad"), "--stage", "1",
                "--snapshot-every", "-1", check=False)
    assert bad.returncode == 2 and "snapshot_every=-1" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.parametrize(("value", "message"), [
    ("-3", "zeta=-3 (--env-kwarg): not a turbulence in [0, 10], and the curriculum stage sets zeta"),
    ("5", "zeta=5 (--env-kwarg): the curriculum stage sets zeta (--stage 1: zeta=2, --stage 2: zeta=3"),
])
def test_a_zeta_env_kwarg_is_refused_naming_the_stages(tmp_path: Path, capsys, value: str, message: str) -> None:
    """Each stage sets its own zeta: an --env-kwarg zeta would be overwritten by it without a word."""
    from sb3_plume.cli.main import main

    out = tmp_path / "run"
    assert main(["train", "--stage", "1", "--episodes", "2", "--output", str(out), "--no-progress",
                 "--env-kwarg", f"zeta={value}"]) == 2
    err = capsys.readouterr().err
    assert message in err and "zeta_range" in err and not out.exists()


@pytest.mark.parametrize(("stage", "item", "message"), [
    ("1", "max_episode_seconds=abc", "could not convert string to float: 'abc'"),
    ("1", "threshold=[1, 2]", "not 'list'"),  # a TypeError inside the env, reported as one line too
    ("all", "max_episode_seconds=-5", "max_episode_seconds=-5.0 is outside the accepted range"),
])
def test_a_bad_env_kwarg_fails_before_any_stage_trains(tmp_path: Path, capsys, stage: str, item: str,
                                                       message: str) -> None:
    from sb3_plume.cli.main import main

    out = tmp_path / "run"
    assert main(["train", "--algo", "td3", "--config", str(small_config("td3", tmp_path)), "--stage", stage,
                 "--episodes", "2", "--output", str(out), "--no-progress", "--env-kwarg", item]) == 2
    err = capsys.readouterr().err
    assert f"stage 1's env does not accept its keywords (--env-kwarg {item.split('=')[0]}=" in err and message in err
    assert not (out / "stage1").exists()


def test_resume_with_nothing_to_resume_says_so(tmp_path: Path) -> None:
    config, out = small_config("td3", tmp_path), tmp_path / "run"
    done = train("--algo", "td3", "--config", str(config), "--output", str(out), "--episodes", "2", "--stage", "1",
                 "--eval-episodes", "0", "--resume")
    assert f"--resume: nothing to resume in {out}" in done.stderr and (out / "stage1" / "model.zip").is_file()
    again = train("--algo", "td3", "--config", str(config), "--output", str(out), "--episodes", "2", "--stage", "1",
                  "--eval-episodes", "0", "--resume")
    assert "nothing to resume" not in again.stderr and "stage 1 already finished" in again.stderr
