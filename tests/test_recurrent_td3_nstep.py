"""n-step critic targets: sums of n rewards, cut at an episode's end and at the end of the replayed window."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_plume.recurrent_td3 import RecurrentTD3
from sb3_plume.recurrent_td3.type_aliases import EpisodicReplayBufferSamples


def samples(rewards, dones, mask) -> EpisodicReplayBufferSamples:
    """Time-major (L, N) tensors as the update sees them (observations are not read by the n-step sum)."""
    rewards, dones, mask = (th.tensor(np.asarray(x, dtype=np.float32)).T for x in (rewards, dones, mask))
    length, n = rewards.shape
    zeros = th.zeros(length, n, 1)
    return EpisodicReplayBufferSamples(zeros, zeros, zeros, dones, rewards, mask, zeros[..., :0], zeros[..., :0])


def brute_force(rewards, dones, mask, bootstrap, gamma, n):
    """y_t for every step of each (N,) sequence, written out term by term."""
    targets = np.zeros_like(np.asarray(rewards, dtype=float))
    for i, (r, d, m, q) in enumerate(zip(rewards, dones, mask, bootstrap, strict=True)):
        valid = max(k for k in range(len(m)) if m[k]) + 1
        for t in range(len(r)):
            horizon = max(1, min(n, valid - t))
            ret = sum(gamma**k * r[t + k] for k in range(horizon) if t + k < len(r))
            last = min(t + horizon - 1, len(r) - 1)
            targets[i, t] = ret + gamma**horizon * (1 - d[last]) * q[last]
    return targets


@pytest.mark.parametrize("n", [1, 3, 5])
def test_n_step_targets_match_the_written_out_sum(n):
    model = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), n_step=n, gamma=0.9,
                         policy_kwargs=dict(net_arch=[8], features_dim=8, rnn_hidden_size=8))
    rng = np.random.default_rng(n)
    # Sequence 0: an episode that terminates at its 6th step (then padding). Sequence 1: a window cut mid-episode
    # after 2 burn-in steps (mask 0) and 5 loss steps (no done: it bootstraps at the window's end). Sequence 2: a
    # truncated episode (last step not done: it bootstraps from the truncation's next observation).
    mask = [[1, 1, 1, 1, 1, 1, 0, 0], [0, 0, 1, 1, 1, 1, 1, 0], [1, 1, 1, 1, 0, 0, 0, 0]]
    dones = [[0, 0, 0, 0, 0, 1, 0, 0], [0] * 8, [0] * 8]
    rewards = rng.normal(size=(3, 8)) * np.asarray(mask)
    bootstrap = rng.normal(size=(3, 8))
    data = samples(rewards, dones, mask)
    got = model._n_step_targets(data, th.tensor(bootstrap, dtype=th.float32).T).T.numpy()
    expected = brute_force(rewards, dones, mask, bootstrap, 0.9, n)
    np.testing.assert_allclose(got * np.asarray(mask), expected * np.asarray(mask), rtol=1e-5, atol=1e-5)
    if n == 1:  # one step is the plain TD target
        one = data.rewards + (1 - data.dones) * 0.9 * th.tensor(bootstrap, dtype=th.float32).T
        np.testing.assert_allclose(got, one.T.numpy(), rtol=1e-6)


def test_n_step_learns_and_is_validated():
    model = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), n_step=3, learning_starts=50,
                         sequence_length=8, burn_in=2, policy_kwargs=dict(net_arch=[8], features_dim=8,
                                                                          rnn_hidden_size=8))
    model.learn(300)
    assert model._n_updates > 0
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="n_step=.* must be an integer in"):
            RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), n_step=bad)
