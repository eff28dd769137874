"""The two-branch recurrent actor and critics of Fig. 3 of "Robotic Odor Source Localization via End-to-End
Recurrent Deep Reinforcement Learning", built from one memory module."""

from __future__ import annotations

import torch as th
from torch import nn

from sb3_plume.recurrent_td3.type_aliases import TorchRNNStates

RNN_CLASSES: dict[str, type[nn.LSTM] | type[nn.GRU]] = {"lstm": nn.LSTM, "gru": nn.GRU}


def mlp_head(input_dim: int, net_arch: list[int], output_dim: int, activation_fn: type[nn.Module]) -> nn.Sequential:
    """Linear layers after the concatenation of the two branches, ending in a linear output layer."""
    layers: list[nn.Module] = []
    for width in net_arch:
        layers += [nn.Linear(input_dim, width), activation_fn()]
        input_dim = width
    layers.append(nn.Linear(input_dim, output_dim))
    return nn.Sequential(*layers)


class MemoryEncoder(nn.Module):
    """
    Branch 2 of Fig. 3: Linear → activation → RNN over the history of past (observation, action) pairs.

    The memory feature at step t is the RNN's top-layer hidden state after consuming the pairs of
    steps 0 … t−1, so it summarises h_t and never sees o_t; before the first pair it is the zero
    initial state (h_1 = 0 in the paper).

    :param input_dim: Size of one history element (observation size + action size)
    :param features_dim: Width of the linear layer in front of the RNN
    :param hidden_size: RNN hidden size (the memory feature size)
    :param n_layers: Number of stacked RNN layers
    :param rnn_type: ``"lstm"`` or ``"gru"``
    :param activation_fn: Activation after the linear layer
    """

    def __init__(
        self,
        input_dim: int,
        features_dim: int,
        hidden_size: int,
        n_layers: int,
        rnn_type: str,
        activation_fn: type[nn.Module],
    ):
        super().__init__()
        if rnn_type not in RNN_CLASSES:
            raise ValueError(f"rnn_type must be one of {sorted(RNN_CLASSES)}, not {rnn_type!r}")
        self.hidden_size = hidden_size
        self.n_layers = n_layers
        self.is_lstm = rnn_type == "lstm"
        self.pre = nn.Sequential(nn.Linear(input_dim, features_dim), activation_fn())
        # Time-major sequences: the CPU (oneDNN) kernels work time-major, batch_first would transpose.
        self.rnn = RNN_CLASSES[rnn_type](features_dim, hidden_size, n_layers)
        for name, param in self.rnn.named_parameters():
            # Orthogonal recurrent weights keep the gradient norm steady through 200 steps.
            if name.startswith("weight_hh"):
                nn.init.orthogonal_(param)
            elif name.startswith("bias"):
                nn.init.zeros_(param)

    @property
    def n_states(self) -> int:
        """Number of state tensors: 2 (h, c) for an LSTM, 1 (h) for a GRU."""
        return 2 if self.is_lstm else 1

    def sequence(self, history: th.Tensor, float_output: bool = True) -> th.Tensor:
        """
        Memory features of every step of whole episodes, replayed from a zero state.

        :param history: (L, N, input_dim) time-major pairs (o_k, a_k) of steps k = 0 … L−1
        :param float_output: Return fp32 even under autocast (for fp32 heads). ``False`` keeps the RNN's
            output dtype (bf16 under bf16 autocast) for heads that run under autocast too: the same
            values, without the copies to fp32 and back to bf16 of every memory tensor
        :return: (L + 1, N, hidden_size); index t summarises steps < t, so ``[:-1]`` serves Q(h_t)
            and ``[1:]`` serves the target's Q(h_{t+1}) from one RNN pass
        """
        outputs, _ = self.rnn(self.pre(history))
        memory = th.cat([outputs.new_zeros(1, *outputs.shape[1:]), outputs], dim=0)
        return memory.float() if float_output else memory

    def step(self, pair: th.Tensor, states: TorchRNNStates) -> TorchRNNStates:
        """
        Advance the online state by one (o_t, a_t) pair.

        :param pair: (B, input_dim)
        :param states: each (n_layers, B, hidden_size)
        :return: the advanced states
        """
        inputs = self.pre(pair).unsqueeze(0)
        if self.is_lstm:
            _, (h, c) = self.rnn(inputs, (states[0].contiguous(), states[1].contiguous()))
            return h, c
        _, h = self.rnn(inputs, states[0].contiguous())
        return (h,)

    @staticmethod
    def features(states: TorchRNNStates) -> th.Tensor:
        """Memory feature of an online state: the top layer's hidden state, (B, hidden_size)."""
        return states[0][-1]


class RecurrentActor(nn.Module):
    """
    Actor μ(o_t, h_t) of Fig. 3: branch 1 sees o_t, branch 2 the history; concat → MLP → tanh.

    :param obs_dim: Observation size
    :param action_dim: Action size
    :param features_dim: Width of branch 1 and of the layer in front of the RNN
    :param hidden_size: RNN hidden size
    :param n_layers: Number of stacked RNN layers
    :param rnn_type: ``"lstm"`` or ``"gru"``
    :param net_arch: Hidden layer widths after the concatenation
    :param activation_fn: Activation function
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        features_dim: int,
        hidden_size: int,
        n_layers: int,
        rnn_type: str,
        net_arch: list[int],
        activation_fn: type[nn.Module],
    ):
        super().__init__()
        self.current = nn.Sequential(nn.Linear(obs_dim, features_dim), activation_fn())
        self.memory = MemoryEncoder(obs_dim + action_dim, features_dim, hidden_size, n_layers, rnn_type, activation_fn)
        self.head = nn.Sequential(mlp_head(features_dim + hidden_size, net_arch, action_dim, activation_fn), nn.Tanh())

    def memory_sequence(self, observations: th.Tensor, actions: th.Tensor, float_output: bool = True) -> th.Tensor:
        """(L + 1, N, hidden) memory features of time-major replayed episodes (see ``MemoryEncoder.sequence``)."""
        return self.memory.sequence(th.cat([observations, actions], dim=-1), float_output)

    def pre_activation(self, observations: th.Tensor, memory: th.Tensor) -> th.Tensor:
        """The action before the final tanh (unbounded)."""
        return self.head[0](th.cat([self.current(observations), memory], dim=-1))

    def forward(self, observations: th.Tensor, memory: th.Tensor) -> th.Tensor:
        """Scaled action in [−1, 1] from the current observation and the memory feature (any batch shape)."""
        return self.head(th.cat([self.current(observations), memory], dim=-1))


class RecurrentQNetwork(nn.Module):
    """Head of one critic Q(o_t, h_t, a_t): branch 1 sees [o_t, a_t]; concat with memory → MLP → 1.

    ``obs_dim`` counts what branch 1 reads besides the action: the observation, and for an asymmetric critic
    the privileged state after it ([o_t, s_t]); ``hidden_size`` 0 for a critic without memory.
    """

    def __init__(self, obs_dim: int, action_dim: int, features_dim: int, hidden_size: int,
                 net_arch: list[int], activation_fn: type[nn.Module]):  # fmt: skip
        super().__init__()
        self.current = nn.Sequential(nn.Linear(obs_dim + action_dim, features_dim), activation_fn())
        self.head = mlp_head(features_dim + hidden_size, net_arch, 1, activation_fn)

    def forward(self, observations: th.Tensor, actions: th.Tensor, memory: th.Tensor) -> th.Tensor:
        current = self.current(th.cat([observations, actions], dim=-1))
        return self.head(th.cat([current, memory], dim=-1)).squeeze(-1)


class RecurrentCritic(nn.Module):
    """
    ``n_critics`` recurrent critics of Fig. 3, each with its own history LSTM unless ``share_memory``.

    Separate memories are the pomdp-baselines recommendation (shared ones trained worse);
    ``share_memory=True`` makes the twins read one memory, trained by both critics' losses, which
    halves the recurrent cost of the critic update.

    :param obs_dim: Observation size
    :param action_dim: Action size
    :param features_dim: Width of branch 1 and of the layer in front of the RNN
    :param hidden_size: RNN hidden size
    :param n_layers: Number of stacked RNN layers
    :param rnn_type: ``"lstm"`` or ``"gru"``
    :param net_arch: Hidden layer widths after the concatenation
    :param activation_fn: Activation function
    :param n_critics: Number of critics (2 for TD3, 1 for RDPG)
    :param share_memory: Whether all critics share one memory encoder
    :param state_dim: Size of a privileged state s_t that branch 1 reads beside o_t (an asymmetric critic,
        Pinto et al. 2018; with the history, Baisero & Amato 2022's unbiased history-state critic). 0: none
    :param use_memory: ``False``: no history RNN, the critic is an MLP of (o_t, s_t, a_t) (needs ``state_dim``)
    """

    def __init__(
        self,
        obs_dim: int,
        action_dim: int,
        features_dim: int,
        hidden_size: int,
        n_layers: int,
        rnn_type: str,
        net_arch: list[int],
        activation_fn: type[nn.Module],
        n_critics: int = 2,
        share_memory: bool = False,
        state_dim: int = 0,
        use_memory: bool = True,
    ):
        super().__init__()
        if not use_memory and state_dim < 1:
            raise ValueError("a critic without memory (use_memory=False) needs a privileged state (state_dim >= 1): "
                             "on a POMDP an observation alone does not decide the return")
        self.n_critics = n_critics
        self.state_dim = state_dim
        self.use_memory = use_memory
        n_memories = (1 if share_memory else n_critics) if use_memory else 0
        self.memories = nn.ModuleList(
            MemoryEncoder(obs_dim + action_dim, features_dim, hidden_size, n_layers, rnn_type, activation_fn)
            for _ in range(n_memories)
        )
        memory_size = hidden_size if use_memory else 0
        self.q_networks = nn.ModuleList(
            RecurrentQNetwork(obs_dim + state_dim, action_dim, features_dim, memory_size, net_arch, activation_fn)
            for _ in range(n_critics)
        )

    def memory_sequences(self, observations: th.Tensor, actions: th.Tensor,
                         float_output: bool = True) -> list[th.Tensor]:
        """One (L + 1, N, hidden) memory sequence per critic (the same tensor when shared), time-major
        (``float_output``: see ``MemoryEncoder.sequence``)."""
        if not self.use_memory:  # empty memory features: the heads read (o_t, s_t, a_t) alone
            return [observations.new_zeros(observations.shape[0] + 1, *observations.shape[1:-1], 0)] * self.n_critics
        history = th.cat([observations, actions], dim=-1)
        sequences = [memory.sequence(history, float_output) for memory in self.memories]
        return sequences * self.n_critics if len(sequences) == 1 else sequences

    def first_memory_sequence(self, observations: th.Tensor, actions: th.Tensor, float_output: bool = True
                              ) -> th.Tensor:
        """The first critic's (L + 1, N, hidden) memory sequence alone (what the actor loss reads)."""
        if not self.use_memory:
            return observations.new_zeros(observations.shape[0] + 1, *observations.shape[1:-1], 0)
        return self.memories[0].sequence(th.cat([observations, actions], dim=-1), float_output)

    def forward(self, observations: th.Tensor, actions: th.Tensor, memories: list[th.Tensor]) -> list[th.Tensor]:
        """Q-values of every critic, each shaped like the batch dims of ``observations``."""
        return [q_net(observations, actions, memory) for q_net, memory in zip(self.q_networks, memories, strict=True)]

    def q1_forward(self, observations: th.Tensor, actions: th.Tensor, memory: th.Tensor) -> th.Tensor:
        """Q-value of the first critic only (the actor's objective, as in TD3 and the paper's Eq. 7)."""
        return self.q_networks[0](observations, actions, memory)
