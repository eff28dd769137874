"""Typed containers shared by the recurrent TD3 buffer, policy and algorithm."""

from typing import NamedTuple

import numpy as np
import torch as th

# Recurrent state as SB3's recurrent ``predict`` exchanges it: (h, c) for an LSTM, (h,) for a GRU,
# each array shaped (n_layers, n_envs, hidden_size).
RNNStates = tuple[np.ndarray, ...]
TorchRNNStates = tuple[th.Tensor, ...]


class EpisodicReplayBufferSamples(NamedTuple):
    """A minibatch of whole episodes, zero-padded to the longest one of the batch (length L).

    Per-step tensors are shaped (N, L, ·) and scalars (N, L); ``mask`` is 1 on the steps that enter the
    losses, 0 on padding and on burn-in steps (training windows).
    ``dones`` already excludes time-limit truncations, so ``1 - dones`` is the bootstrap factor.
    ``states`` and ``next_states`` hold the privileged state s_t and s_{t+1} for an asymmetric critic, (N, L, K);
    K = 0 (empty) without one.
    ``returns`` holds each step's Monte-Carlo return, the discounted sum of the rewards from that step to the
    episode's end, and ``return_known`` 1 where that episode ended in a terminal state (0 after a truncation, whose
    return is unknown); both (N, L), or None when the buffer does not compute returns (``return_discount``).
    """

    observations: th.Tensor
    actions: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    mask: th.Tensor
    states: th.Tensor
    next_states: th.Tensor
    returns: th.Tensor | None = None
    return_known: th.Tensor | None = None
