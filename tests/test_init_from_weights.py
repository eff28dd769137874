"""Saved models whose optimizer states are laid out otherwise (e.g. another number of parameter groups) are refused
with a clear error: shipped agents are weights-only exports, and a model .zip is read by the version that wrote it."""

from __future__ import annotations

import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.save_util import load_from_zip_file, save_to_zip_file

from sb3_plume.experiments.curriculum import init_from_weights
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(seed: int, units: int = 8) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10, batch_size=4, seed=seed,
                        policy_kwargs=dict(net_arch=[units], features_dim=8, rnn_hidden_size=8))


def test_init_from_a_model_of_another_optimizer_layout_is_a_clear_error(tmp_path):
    trained = small_model(0)
    trained.learn(40)
    trained.save(tmp_path / "model")
    data, weights, variables = load_from_zip_file(tmp_path / "model.zip")
    groups = weights["actor.optimizer"]["param_groups"]
    params = groups[0]["params"]
    groups[:] = [{**groups[0], "params": params[:2]}, {**groups[0], "params": params[2:]}]
    save_to_zip_file(tmp_path / "older.zip", data=data, params=weights, pytorch_variables=variables)
    with pytest.raises(ValueError, match=r"init_from=.*older.zip.* does not fit the networks of this config: .*"
                                         r"parameter groups"):
        init_from_weights(small_model(1), str(tmp_path / "older.zip"), "rtd3", "cpu")
    # The model it came from loads as it was saved.
    assert init_from_weights(small_model(1), str(tmp_path / "model.zip"), "rtd3", "cpu").endswith("model.zip")


def test_other_mismatches_still_fail():
    source, other = small_model(0), small_model(0, units=16)
    with pytest.raises((RuntimeError, ValueError)):
        other.set_parameters({"policy": source.policy.state_dict()}, exact_match=True, device="cpu")
