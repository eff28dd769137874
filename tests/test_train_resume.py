"""Interrupted stages resume from their last checkpoint and end as the uninterrupted run does."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from stable_baselines3.common.callbacks import BaseCallback
from test_train_cli import small_config

from sb3_plume.experiments.curriculum import run_training
from sb3_plume.experiments.settings import TrainSettings
from sb3_plume.experiments.training import latest_checkpoint, load_checkpoint_state


class CrashAfter(BaseCallback):
    """Raise between episodes once ``episodes`` episodes are done (after the checkpoint callback ran)."""

    def __init__(self, episodes: int) -> None:
        super().__init__()
        self.episodes = episodes

    def _on_step(self) -> bool:
        return True

    def _on_rollout_start(self) -> None:
        if self.model._episode_num >= self.episodes:
            raise RuntimeError("simulated crash")


def settings(algo: str, config: Path, out: Path, resume: bool = False) -> TrainSettings:
    return TrainSettings(algo=algo, stage="1", config=config, episodes=12, output=out, seed=3, resume=resume,
                         checkpoint_every=4, eval_every=5, eval_episodes=1, progress=False)


def episodes_log(out: Path) -> list[dict]:
    """Episode records without their wall-clock times (which differ between any two runs)."""
    episodes = json.loads((out / "stage1" / "episodes.json").read_text())["episodes"]
    return [{k: v for k, v in e.items() if k != "wall"} for e in episodes]


@pytest.mark.parametrize("algo", ["td3", "rtd3"])
def test_resume_after_crash_matches_uninterrupted_run(tmp_path: Path, algo: str) -> None:
    config = small_config(algo, tmp_path)
    whole = run_training(settings(algo, config, tmp_path / "whole"))[0]

    out = tmp_path / "crashed"
    with pytest.raises(RuntimeError, match="simulated crash"):
        run_training(settings(algo, config, out), [CrashAfter(10)])
    checkpoint = latest_checkpoint(out / "stage1")
    assert checkpoint is not None and checkpoint.name == "ep0000008"  # lost less than one interval (4)
    state = load_checkpoint_state(checkpoint)
    assert state["stage_episodes"] == 8 and len(state["episodes_log"]) == 8
    assert (checkpoint / "replay_buffer.pkl").is_file()
    assert not list((out / "stage1" / "checkpoints").glob("*.tmp"))

    with pytest.raises(ValueError, match="pass --resume"):
        run_training(settings(algo, config, out))
    resumed = run_training(settings(algo, config, out, resume=True))[0]
    assert resumed["resumed_at"] == [8]
    for key in ("episodes", "timesteps", "total_episodes", "replay_buffer_size", "final_parameters", "mean_reward"):
        assert resumed[key] == whole[key], key
    assert episodes_log(out) == episodes_log(tmp_path / "whole")
    saved = [json.loads((o / "stage1" / "summary.json").read_text()) for o in (out, tmp_path / "whole")]
    assert saved[0]["eval_history"] == saved[1]["eval_history"]  # NaN search times are null in the JSON


def test_resume_after_kill(tmp_path: Path) -> None:
    """A training process killed mid-stage continues from its checkpoint with the replay buffer kept."""
    config, out = small_config("td3", tmp_path), tmp_path / "run"
    cmd = [sys.executable, "-m", "sb3_plume", "train", "--no-progress", "--algo", "td3", "--stage", "1",
           "--config", str(config), "--output", str(out), "--episodes", "400", "--checkpoint-every", "5",
           "--eval-episodes", "0"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        deadline = time.time() + 120
        while latest_checkpoint(out / "stage1") is None or \
                load_checkpoint_state(latest_checkpoint(out / "stage1"))["stage_episodes"] < 10:
            assert proc.poll() is None and time.time() < deadline, "no checkpoint was written"
            time.sleep(0.2)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    state = load_checkpoint_state(latest_checkpoint(out / "stage1"))
    done = state["stage_episodes"]
    assert done % 5 == 0 and done >= 10

    from sb3_plume.experiments.training import load_checkpoint_model, make_training_env

    model = load_checkpoint_model("td3", latest_checkpoint(out / "stage1"), make_training_env(2.0, 0))
    steps = sum(e["length"] for e in state["episodes_log"])
    assert model.replay_buffer.size() == steps == model.num_timesteps
    assert model._episode_num == done

    cmd[cmd.index("400")] = str(done + 3)
    subprocess.run([*cmd, "--resume"], check=True, capture_output=True, env=env, timeout=120)
    summary = json.loads((out / "stage1" / "summary.json").read_text())
    assert summary["episodes"] == done + 3 and summary["resumed_at"] == [done]
    assert summary["replay_buffer_size"] >= steps


def test_batched_envs_resume_losing_at_most_one_checkpoint_interval(tmp_path: Path) -> None:
    """n_envs > 1: the episodes running at the checkpoint restart; finished ones are neither lost nor repeated."""
    config = small_config("rtd3", tmp_path, n_envs=3, train_freq=[5, "step"], gradient_steps_per_episode=1.0)
    out = tmp_path / "crashed"
    with pytest.raises(RuntimeError, match="simulated crash"):
        run_training(settings("rtd3", config, out), [CrashAfter(10)])
    checkpoint = latest_checkpoint(out / "stage1")
    state = load_checkpoint_state(checkpoint)
    done = state["stage_episodes"]
    assert 4 <= done < 10 and len(state["episodes_log"]) == done  # at most one interval (4) behind the crash
    assert sum(state["first_episodes"]) == done  # the 3 running episodes are restarted, not skipped
    resumed = run_training(settings("rtd3", config, out, resume=True))[0]
    assert resumed["resumed_at"] == [done] and resumed["episodes"] >= 12
    before = [{k: v for k, v in e.items() if k != "wall"} for e in state["episodes_log"]]
    assert episodes_log(out)[:done] == before  # the checkpointed records are kept as they were


def test_batched_envs_train_deterministically(tmp_path: Path) -> None:
    """With per-(env, episode) reset seeds, two runs of the batched env with one seed are identical."""
    config = small_config("rtd3", tmp_path, n_envs=3, train_freq=[5, "step"], gradient_steps_per_episode=1.0,
                          sequence_length=8, burn_in=4, autocast="bfloat16")
    runs = [run_training(settings("rtd3", config, tmp_path / name))[0] for name in ("a", "b")]
    assert runs[0]["final_parameters"] == runs[1]["final_parameters"]
    assert episodes_log(tmp_path / "a") == episodes_log(tmp_path / "b")
    assert len({e["length"] for e in episodes_log(tmp_path / "a")}) > 1  # real, varied episodes
