"""Saved models whose optimizer states are laid out otherwise (an older version's parameter groups): ``load`` and
``--init-from`` read the networks, with a warning, and the optimizers start fresh."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.save_util import load_from_zip_file, save_to_zip_file

from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(seed: int, units: int = 8) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10, batch_size=4, seed=seed,
                        policy_kwargs=dict(net_arch=[units], features_dim=8, rnn_hidden_size=8))


@pytest.fixture
def older_layout(tmp_path):
    """A trained model, and the path of a copy whose actor optimizer had two parameter groups (an RNN learning
    rate apart from the heads'), as models saved before that split was removed."""
    trained = small_model(0)
    trained.learn(40)
    trained.save(tmp_path / "model")
    data, weights, variables = load_from_zip_file(tmp_path / "model.zip")
    groups = weights["actor.optimizer"]["param_groups"]
    params = groups[0]["params"]
    groups[:] = [{**groups[0], "params": params[:2]}, {**groups[0], "params": params[2:]}]
    save_to_zip_file(tmp_path / "older.zip", data=data, params=weights, pytorch_variables=variables)
    return trained, tmp_path / "older.zip"


def assert_same_networks(a: RecurrentTD3, b: RecurrentTD3) -> None:
    for name, tensor in a.policy.state_dict().items():
        assert th.equal(tensor, b.policy.state_dict()[name]), name


def test_load_reads_the_networks_of_an_older_optimizer_layout(older_layout):
    trained, path = older_layout
    with pytest.warns(UserWarning, match="the networks are loaded, the optimizers start fresh"):
        loaded = RecurrentTD3.load(path, device="cpu")
    assert_same_networks(trained, loaded)
    assert loaded.actor.optimizer.state_dict()["state"] == {}
    observation = np.zeros(trained.observation_space.shape, dtype=np.float32)
    assert np.array_equal(trained.predict(observation, deterministic=True)[0],
                          loaded.predict(observation, deterministic=True)[0])


def test_init_from_an_older_optimizer_layout_trains_on(older_layout):
    trained, path = older_layout
    _, weights, _ = load_from_zip_file(path)
    fresh = small_model(1)
    with pytest.warns(UserWarning, match="the optimizers start fresh"):
        fresh.set_parameters(weights, exact_match=True, device="cpu")
    assert_same_networks(trained, fresh)
    fresh.learn(20)  # trains on from the loaded networks


def test_other_mismatches_still_fail():
    source, other = small_model(0), small_model(0, units=16)
    with pytest.raises((RuntimeError, ValueError)):
        other.set_parameters({"policy": source.policy.state_dict()}, exact_match=True, device="cpu")
