"""scripts/critic_accuracy.py: a model's critic against the returns of fresh episodes, written with its command."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

from sb3_plume.experiments.settings import load_hyperparams
from sb3_plume.experiments.training import build_model, make_training_env, split_hyperparams

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "zoo_configs" / "experiments" / "rtd3_residual_surge_cast_own_search.yml"


def load_script():
    spec = importlib.util.spec_from_file_location("critic_accuracy", ROOT / "scripts" / "critic_accuracy.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_critic_accuracy_compares_q_with_the_episodes_returns(tmp_path):
    kwargs, env_kwargs, n_envs = split_hyperparams(load_hyperparams(CONFIG, "rtd3"))
    model = build_model("rtd3", kwargs, make_training_env(2.0, 0, env_kwargs, n_envs), seed=0)
    model.save(tmp_path / "model.zip")
    out = tmp_path / "accuracy.md"
    script = load_script()
    assert script.main([str(tmp_path / "model.zip"), "--config", str(CONFIG), "--episodes", "8", "--batches", "2",
                        "--out", str(out)]) == 0
    result = json.loads(out.with_suffix(".json").read_text())
    assert result["episodes"] >= 8 and result["steps_compared"] > 0
    assert abs(result["bias"] - (result["mean_q"] - result["mean_return"])) < 1e-3
    # An untrained critic outputs about 0 whatever the outcome: it is off by the returns themselves.
    assert abs(result["mean_q"]) < 5 and result["rmse"] > 0.5 * result["return_std"]
    assert "python scripts/critic_accuracy.py" in out.read_text()
