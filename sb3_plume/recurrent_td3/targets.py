"""Critic targets beyond one-step TD: mixed Monte Carlo (Ostrovski et al. 2017, https://arxiv.org/abs/1703.01310)."""

from __future__ import annotations

import torch as th

from sb3_plume.recurrent_td3.type_aliases import EpisodicReplayBufferSamples


def mix_monte_carlo(td_targets: th.Tensor, data: EpisodicReplayBufferSamples, weight: float) -> th.Tensor:
    """(1 - beta) y_t + beta G_t on the steps of episodes that ended in a terminal state, y_t elsewhere.

    y_t is the TD target and G_t the discounted return of the replayed episode from step t to its end, which the
    buffer stores when the episode closes (``return_discount``). Credit for the episode's outcome then reaches
    every step at once rather than one bootstrap per update, at the price of the behaviour policy's exploration
    in G_t. A truncated episode's return is unknown, so its steps keep y_t.

    :param td_targets: y_t, (L, N)
    :param data: The replayed batch, time-major, with ``returns`` and ``return_known``
    :param weight: beta in [0, 1]
    :return: The mixed targets, (L, N)
    """
    if data.returns is None or data.return_known is None:
        raise ValueError("monte_carlo_weight > 0 needs a replay buffer that stores returns (return_discount)")
    mixed = (1 - weight) * td_targets + weight * data.returns
    return th.where(data.return_known > 0, mixed, td_targets)
