"""The RL fine-tuning recipe of the imitation agent: the student's actor, fresh privileged critics, its anchor."""

from __future__ import annotations

from pathlib import Path

import torch as th
import yaml
from test_train_cli import train

from sb3_plume import pretrained
from sb3_plume.envs import PLUME_TRACKING_ID
from sb3_plume.experiments.settings import CONFIG_DIR
from sb3_plume.recurrent_td3 import RecurrentTD3


def test_fine_tuning_starts_from_the_students_actor_with_fresh_privileged_critics(tmp_path: Path) -> None:
    out = tmp_path / "run"
    train("--config", str(CONFIG_DIR / "rtd3_dagger_rl.yml"), "--stage", "1", "--episodes", "3", "--eval-episodes",
          "0", "--output", str(out), "--init-from", "pretrained:rtd3_dagger_plume", "--env-kwarg",
          "max_episode_seconds=60")
    model = RecurrentTD3.load(out / "stage1" / "model.zip", device="cpu")
    student = th.load(Path(pretrained.resolve("pretrained:rtd3_dagger_plume")) / "policy.pt", weights_only=True)
    actor = {k.removeprefix("actor."): v for k, v in student.items() if k.startswith("actor.")}
    # The critic warm-up outlasts three episodes: the actor is still the student's, and so is its anchor.
    assert all(th.equal(model.actor.state_dict()[k], v) for k, v in actor.items())
    assert all(th.equal(model._anchor_weights[k], v) for k, v in actor.items())
    assert model.privileged_state_dim == 7 and model.anchor_weight > 0
    # The critics read the privileged state: their first layers are wider than the student's plain critics'.
    critic_keys = [k for k in student if k.startswith("critic.")]
    assert any(model.policy.state_dict()[k].shape != student[k].shape for k in critic_keys)


def test_an_actor_of_other_sizes_is_a_clear_error(tmp_path: Path) -> None:
    data = yaml.safe_load((CONFIG_DIR / "rtd3_dagger_rl.yml").read_text())
    data[PLUME_TRACKING_ID]["policy_kwargs"] = "dict(net_arch=[16], features_dim=16, rnn_hidden_size=16, " \
                                               "privileged_state_dim=7)"
    config = tmp_path / "wrong.yml"
    config.write_text(yaml.safe_dump(data))
    proc = train("--config", str(config), "--stage", "1", "--episodes", "2", "--eval-episodes", "0", "--output",
                 str(tmp_path / "run"), "--init-from", "pretrained:rtd3_dagger_plume", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "does not fit the networks of this config" in proc.stderr
