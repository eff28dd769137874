"""--init-from with a saved model whose optimizer states are laid out otherwise: the networks load, with a warning."""

from __future__ import annotations

import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.save_util import load_from_zip_file

from sb3_plume.experiments.curriculum import load_model_weights
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(seed: int) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10, batch_size=4, seed=seed,
                        policy_kwargs=dict(net_arch=[8], features_dim=8, rnn_hidden_size=8))


def test_optimizer_states_of_another_layout_are_dropped_and_the_networks_kept(tmp_path):
    trained = small_model(0)
    trained.learn(40)
    trained.save(tmp_path / "model")
    _, weights, _ = load_from_zip_file(tmp_path / "model.zip")
    # A version whose actor optimizer had two parameter groups (an RNN learning rate apart from the heads').
    groups = weights["actor.optimizer"]["param_groups"]
    params = groups[0]["params"]
    groups[:] = [{**groups[0], "params": params[:2]}, {**groups[0], "params": params[2:]}]

    fresh = small_model(1)
    with pytest.warns(UserWarning, match="the networks are loaded, the optimizers start fresh"):
        load_model_weights(fresh, weights, "cpu")
    for name, tensor in trained.policy.state_dict().items():
        assert th.equal(tensor, fresh.policy.state_dict()[name]), name
    assert fresh.actor.optimizer.state_dict()["state"] == {}
    fresh.learn(20)  # trains on from the loaded networks


def test_other_mismatches_still_fail():
    source, other = small_model(0), RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10,
                                                 policy_kwargs=dict(net_arch=[16], features_dim=8, rnn_hidden_size=8))
    weights = {"policy": source.policy.state_dict()}
    with pytest.raises((RuntimeError, ValueError)):
        load_model_weights(other, weights, "cpu")
