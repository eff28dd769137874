"""Checkpoint averaging of the actor: the mean of the snapshots' actors, the rest from the last, loadable."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv

from sb3_plume.experiments.weight_averaging import average_actor_snapshots
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(units: int = 8) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), learning_starts=10, batch_size=4, seed=0,
                        policy_kwargs=dict(net_arch=[units], features_dim=8, rnn_hidden_size=8))


@pytest.fixture
def snapshots(tmp_path):
    model = small_model()
    paths = []
    for i in range(3):
        model.learn(30, reset_num_timesteps=False)
        paths.append(tmp_path / f"ep{i:07d}.zip")
        model.save(paths[-1])
    return paths


def test_the_actor_is_the_mean_and_the_rest_the_last_snapshot(snapshots, tmp_path):
    out = average_actor_snapshots(snapshots, tmp_path / "averaged")
    averaged = RecurrentTD3.load(out, device="cpu").policy.state_dict()
    each = [RecurrentTD3.load(p, device="cpu").policy.state_dict() for p in snapshots]
    for name, tensor in averaged.items():
        if name.startswith("actor."):
            expected = th.stack([s[name] for s in each]).mean(dim=0)
            assert th.allclose(tensor, expected), name
            assert not th.equal(tensor, each[-1][name]), f"{name} did not change: the snapshots did not differ"
        else:
            assert th.equal(tensor, each[-1][name]), name


def test_averaging_one_snapshot_with_itself_changes_nothing(snapshots, tmp_path):
    out = average_actor_snapshots([snapshots[-1], snapshots[-1]], tmp_path / "same.zip")
    original, same = RecurrentTD3.load(snapshots[-1], device="cpu"), RecurrentTD3.load(out, device="cpu")
    observation = np.zeros(original.observation_space.shape, dtype=np.float32)
    state_a = state_b = None
    for _ in range(5):  # through the recurrent state as well
        a, state_a = original.predict(observation, state=state_a, deterministic=True)
        b, state_b = same.predict(observation, state=state_b, deterministic=True)
        assert np.allclose(a, b)


def test_bad_snapshot_lists_are_clear_errors(snapshots, tmp_path):
    with pytest.raises(ValueError, match="at least 2 snapshots, got 1"):
        average_actor_snapshots(snapshots[:1], tmp_path / "one.zip")
    other = small_model(units=16)
    other.save(tmp_path / "other.zip")
    with pytest.raises(ValueError, match="snapshots of one run are needed"):
        average_actor_snapshots([snapshots[0], tmp_path / "other.zip"], tmp_path / "mixed.zip")
