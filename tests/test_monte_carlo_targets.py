"""Mixed Monte-Carlo critic targets: the buffer's returns to the episode's end, and their mix with the TD target."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env

from sb3_plume.recurrent_td3 import EpisodicReplayBuffer, RecurrentTD3

OBS_SPACE = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
ACTION_SPACE = spaces.Box(-1, 1, shape=(1,), dtype=np.float32)
SMALL = dict(net_arch=[8], features_dim=8, rnn_hidden_size=8)


def add_episode(buffer: EpisodicReplayBuffer, episode: int, rewards: list[float], truncated: bool) -> None:
    """One episode whose observations are [episode, step]; its last step is done (a truncation if ``truncated``)."""
    for t, reward in enumerate(rewards):
        last = t == len(rewards) - 1
        obs = np.array([[episode, t]], dtype=np.float32)
        buffer.add(obs, obs + [0, 1], np.zeros((1, 1)), np.array([reward]), np.array([last]),
                   [{"TimeLimit.truncated": last and truncated}])


def discounted_to_end(rewards: list[float], gamma: float) -> list[float]:
    return [sum(gamma**k * r for k, r in enumerate(rewards[t:])) for t in range(len(rewards))]


EPISODES = {1: ([1.0, 2.0, 3.0, 4.0, 5.0], False), 2: ([-1.0, 0.5, 2.0], True), 3: ([0.0, 0.0, 0.0, 100.0], False)}


def filled_buffer(sequence_length: int | None = None) -> EpisodicReplayBuffer:
    buffer = EpisodicReplayBuffer(100, OBS_SPACE, ACTION_SPACE, device="cpu", sequence_length=sequence_length,
                                  burn_in=1 if sequence_length else 0, return_discount=0.5)
    for episode, (rewards, truncated) in EPISODES.items():
        add_episode(buffer, episode, rewards, truncated)
    return buffer


@pytest.mark.parametrize("sequence_length", [None, 2])
def test_buffer_returns_run_to_the_episode_end_even_in_windows(sequence_length):
    batch = filled_buffer(sequence_length).sample(64)
    assert batch.returns is not None and batch.return_known is not None
    seen = set()
    for row in range(batch.mask.shape[0]):
        for step in np.flatnonzero(batch.mask[row].numpy()):
            episode, t = (int(v) for v in batch.observations[row, step].numpy())
            rewards, truncated = EPISODES[episode]
            # A window cut mid-episode still carries the return to the episode's end, not to the window's.
            assert batch.returns[row, step].item() == pytest.approx(discounted_to_end(rewards, 0.5)[t])
            # A truncated episode's return after the cut is unknown.
            assert batch.return_known[row, step].item() == (0.0 if truncated else 1.0)
            seen.add(episode)
    assert seen == set(EPISODES)


def test_a_buffer_without_a_discount_stores_no_returns_and_bad_discounts_are_refused():
    buffer = EpisodicReplayBuffer(100, OBS_SPACE, ACTION_SPACE, device="cpu")
    add_episode(buffer, 1, [1.0, 2.0], False)
    batch = buffer.sample(2)
    assert batch.returns is None and batch.return_known is None
    for bad in (-0.1, 1.5, "0.9"):
        with pytest.raises(ValueError, match="return_discount=.* must be None or a discount in"):
            EpisodicReplayBuffer(100, OBS_SPACE, ACTION_SPACE, device="cpu", return_discount=bad)


def test_critic_targets_mix_the_return_in_on_terminal_episodes_only():
    model = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), monte_carlo_weight=0.25, gamma=0.9,
                         policy_kwargs=SMALL)
    assert model.replay_buffer.return_discount == 0.9  # the buffer discounts with the algorithm's gamma
    model.learn(450)  # two 200-step Pendulum episodes (truncated) and the start of a third
    assert model.replay_buffer.return_known[:400].sum() == 0  # time-limit truncations: return unknown
    batch = model._time_major(model.replay_buffer.sample(4))
    # Truncated episodes keep the TD target (the same target noise: reseed before each call).
    model.monte_carlo_weight = 0.0
    th.manual_seed(0)
    td = model._critic_targets(batch)
    model.monte_carlo_weight = 0.25
    th.manual_seed(0)
    np.testing.assert_allclose(model._critic_targets(batch).numpy(), td.numpy(), rtol=1e-6)
    # Marked terminal, they get (1 - beta) y + beta G.
    known = batch._replace(return_known=th.ones_like(batch.return_known))
    th.manual_seed(0)
    mixed = model._critic_targets(known)
    np.testing.assert_allclose(mixed.numpy(), (0.75 * td + 0.25 * batch.returns).numpy(), rtol=1e-5, atol=1e-6)


def test_monte_carlo_weight_learns_survives_save_load_and_is_validated(tmp_path):
    model = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), monte_carlo_weight=1.0,
                         learning_starts=50, sequence_length=8, burn_in=2, policy_kwargs=SMALL)
    model.learn(300)
    assert model._n_updates > 0
    model.save(tmp_path / "model")
    assert RecurrentTD3.load(tmp_path / "model").monte_carlo_weight == 1.0
    for bad in (-0.5, 1.01, True, "0.5"):
        with pytest.raises(ValueError, match="monte_carlo_weight=.* must be a number in"):
            RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), monte_carlo_weight=bad)
    without = RecurrentTD3("MlpLstmPolicy", make_vec_env("Pendulum-v1", seed=0), monte_carlo_weight=0.5,
                           policy_kwargs=SMALL)
    # A buffer built without a discount (e.g. by hand) cannot feed the mixed targets: a clear error, not zeros.
    without.replay_buffer = EpisodicReplayBuffer(1000, without.observation_space, without.action_space, device="cpu")
    with pytest.raises(ValueError, match="monte_carlo_weight > 0 needs a replay buffer that stores returns"):
        without.learn(250)
