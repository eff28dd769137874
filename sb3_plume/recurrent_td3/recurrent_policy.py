"""RecurrentTD3Policy: actor, critics and their targets, with SB3's recurrent ``predict`` contract."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.preprocessing import get_action_dim
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_plume.recurrent_td3.networks import RecurrentActor, RecurrentCritic
from sb3_plume.recurrent_td3.type_aliases import RNNStates, TorchRNNStates


class RecurrentTD3Policy(BasePolicy):
    """
    Policy of recurrent TD3 / RDPG: the two-branch actor and critics of Fig. 3 of
    "Robotic Odor Source Localization via End-to-End Recurrent Deep Reinforcement Learning",
    and their target copies.

    ``predict`` follows sb3-contrib's ``RecurrentPPO``: ``state`` is a tuple of arrays, each
    ``(n_rnn_layers, n_envs, rnn_hidden_size)`` — (h, c) for an LSTM, (h,) for a GRU; ``None`` means
    an empty history; it is reset where ``episode_start`` is true before acting. The memory reads
    past actions too, so the returned state has consumed (o_t, a_t): feed it back with o_{t+1}.

    :param observation_space: Observation space (a ``Box``)
    :param action_space: Action space (a ``Box``)
    :param lr_schedule: Learning rate schedule (could be constant)
    :param net_arch: Hidden layer widths after the two branches are concatenated (Fig. 3: one
        hidden layer, then the output layer)
    :param features_dim: Width of branch 1 and of the linear layer in front of the RNN
    :param rnn_hidden_size: Hidden size of the LSTM / GRU
    :param n_rnn_layers: Number of stacked RNN layers
    :param rnn_type: ``"lstm"`` (the paper) or ``"gru"`` (the paper's future work)
    :param activation_fn: Activation function
    :param n_critics: Number of critics (2 for TD3, 1 for RDPG)
    :param share_critic_rnn: Let the twin critics share one history RNN (faster, see ``RecurrentCritic``)
    :param privileged_state_dim: K > 0 makes the critics asymmetric: they also read a privileged state s_t of K
        values that the env gives in ``info["privileged_state"]`` (in simulation, what the observation hides);
        the actor, ``predict`` and exports never need it. 0: the paper's critics
    :param critic_memory: ``False`` (with ``privileged_state_dim``): critics without a history RNN, MLPs of
        (o_t, s_t, a_t), the cheaper asymmetric variant
    :param zero_initial_action: Start the actor's output layer at zero, so that its first actions are 0: a
        residual agent (the ``ResidualControl`` wrapper) then starts as its base navigator (residual policy learning)
    :param actor_lr_scale: The actor's learning rate is the algorithm's times this, in (0, 10] (1: the critics'):
        below 1 to fine-tune a pretrained actor (e.g. a residual one) while its critics catch up
    :param max_grad_norm: Clip the gradient norm of actor and critics to this value before each optimizer step
        (``None``: no clip, the paper); recurrent gradients through long episodes can explode
    :param optimizer_class: The optimizer to use, ``th.optim.Adam`` by default
    :param optimizer_kwargs: Additional keyword arguments, excluding the learning rate, to pass to the optimizer
    :param normalize_images: Unused (observations are vectors); kept for SB3's constructor contract
    """

    actor: RecurrentActor
    actor_target: RecurrentActor
    critic: RecurrentCritic
    critic_target: RecurrentCritic

    def __init__(
        self,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        features_dim: int = 128,
        rnn_hidden_size: int = 128,
        n_rnn_layers: int = 1,
        rnn_type: str = "lstm",
        activation_fn: type[nn.Module] = nn.ReLU,
        n_critics: int = 2,
        share_critic_rnn: bool = False,
        privileged_state_dim: int = 0,
        critic_memory: bool = True,
        zero_initial_action: bool = False,
        actor_lr_scale: float = 1.0,
        max_grad_norm: float | None = 10.0,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = False,
    ):
        if not isinstance(observation_space, spaces.Box):
            raise ValueError(f"RecurrentTD3Policy needs a Box observation space, not {observation_space}")
        if not isinstance(action_space, spaces.Box):
            raise ValueError(f"RecurrentTD3Policy needs a Box (continuous) action space, not {action_space}")
        super().__init__(
            observation_space,
            action_space,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=normalize_images,
            squash_output=True,
        )
        self.net_arch = [128] if net_arch is None else list(net_arch)
        self.features_dim = features_dim
        self.rnn_hidden_size = rnn_hidden_size
        self.n_rnn_layers = n_rnn_layers
        self.rnn_type = rnn_type
        self.activation_fn = activation_fn
        self.n_critics = n_critics
        self.share_critic_rnn = share_critic_rnn
        if int(privileged_state_dim) != privileged_state_dim or privileged_state_dim < 0:
            raise ValueError(f"privileged_state_dim={privileged_state_dim!r} must be an integer >= 0")
        self.privileged_state_dim = int(privileged_state_dim)
        self.critic_memory = bool(critic_memory)
        self.zero_initial_action = bool(zero_initial_action)
        scale = actor_lr_scale
        if isinstance(scale, bool) or not (isinstance(scale, int | float) and 0 < scale <= 10):
            raise ValueError(f"actor_lr_scale={actor_lr_scale!r} must be a number in (0, 10]")
        self.actor_lr_scale = float(actor_lr_scale)
        if max_grad_norm is not None and not (isinstance(max_grad_norm, int | float) and max_grad_norm > 0):
            raise ValueError(f"max_grad_norm={max_grad_norm!r} must be None (no clip) or a number > 0")
        self.max_grad_norm = max_grad_norm
        self.obs_dim = int(np.prod(observation_space.shape))
        self.action_dim = get_action_dim(action_space)
        self._build(lr_schedule)

    def _build(self, lr_schedule: Schedule) -> None:
        sizes = dict(
            features_dim=self.features_dim,
            hidden_size=self.rnn_hidden_size,
            n_layers=self.n_rnn_layers,
            rnn_type=self.rnn_type,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
        )
        self.actor = RecurrentActor(self.obs_dim, self.action_dim, **sizes)
        if self.zero_initial_action:
            output_layer = self.actor.head[0][-1]
            nn.init.zeros_(output_layer.weight)
            nn.init.zeros_(output_layer.bias)
        self.actor_target = RecurrentActor(self.obs_dim, self.action_dim, **sizes)
        critic_kwargs = dict(sizes, n_critics=self.n_critics, share_memory=self.share_critic_rnn,
                             state_dim=self.privileged_state_dim, use_memory=self.critic_memory)
        self.critic = RecurrentCritic(self.obs_dim, self.action_dim, **critic_kwargs)
        self.critic_target = RecurrentCritic(self.obs_dim, self.action_dim, **critic_kwargs)
        self.actor_target.load_state_dict(self.actor.state_dict())
        self.critic_target.load_state_dict(self.critic.state_dict())
        # Targets are only updated by polyak averaging.
        self.actor_target.requires_grad_(False)
        self.critic_target.requires_grad_(False)
        self.actor.optimizer = self._make_optimizer(self.actor, lr_schedule(1) * self.actor_lr_scale)  # type: ignore[assignment]
        self.critic.optimizer = self._make_optimizer(self.critic, lr_schedule(1))  # type: ignore[assignment]
        self.actor_target.train(False)
        self.critic_target.train(False)

    def _make_optimizer(self, module: nn.Module, learning_rate: float) -> th.optim.Optimizer:
        return self.optimizer_class(module.parameters(), lr=learning_rate, **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            features_dim=self.features_dim,
            rnn_hidden_size=self.rnn_hidden_size,
            n_rnn_layers=self.n_rnn_layers,
            rnn_type=self.rnn_type,
            activation_fn=self.activation_fn,
            n_critics=self.n_critics,
            share_critic_rnn=self.share_critic_rnn,
            privileged_state_dim=self.privileged_state_dim,
            critic_memory=self.critic_memory,
            zero_initial_action=self.zero_initial_action,
            actor_lr_scale=self.actor_lr_scale,
            max_grad_norm=self.max_grad_norm,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
        )
        return data

    def set_training_mode(self, mode: bool) -> None:
        # nn.Module.train walks every submodule (~0.1 ms, as long as the actor's forward pass at one step):
        # collection asks for eval mode at every step, so switch only when the mode changes.
        if self.actor.training == mode and self.critic.training == mode and self.training == mode:
            return
        self.actor.train(mode)
        self.critic.train(mode)
        self.training = mode

    # --- online acting -------------------------------------------------------------------------

    @property
    def rnn_state_shape(self) -> tuple[int, int, int]:
        """Shape of one env's state array: (n_rnn_layers, 1, rnn_hidden_size)."""
        return (self.n_rnn_layers, 1, self.rnn_hidden_size)

    def initial_state(self, n_envs: int) -> TorchRNNStates:
        """Zero (empty-history) states for ``n_envs`` envs."""
        zeros = th.zeros(self.n_rnn_layers, n_envs, self.rnn_hidden_size, device=self.device)
        return tuple(zeros.clone() for _ in range(self.actor.memory.n_states))

    @staticmethod
    def reset_states(states: TorchRNNStates, episode_starts: th.Tensor) -> TorchRNNStates:
        """Zero the states of the envs where a new episode starts."""
        keep = (1.0 - episode_starts.float()).view(1, -1, 1)
        return tuple(state * keep for state in states)

    def flatten_obs(self, observation: th.Tensor) -> th.Tensor:
        """(B, *obs_shape) → (B, obs_dim) float tensor."""
        return observation.float().reshape(observation.shape[0], self.obs_dim)

    def act(self, observation: th.Tensor, states: TorchRNNStates) -> th.Tensor:
        """Scaled actions μ(o_t, h_t) in [−1, 1], (B, action_dim), from flat observations and states."""
        return self.actor(observation, self.actor.memory.features(states))

    def advance(self, observation: th.Tensor, scaled_action: th.Tensor, states: TorchRNNStates) -> TorchRNNStates:
        """States after appending (o_t, a_t) to the history: h_{t+1} ← h_t, o_t, a_t (Algorithm 1, line 10)."""
        return self.actor.memory.step(th.cat([observation, scaled_action.float()], dim=-1), states)

    def forward(self, observation: th.Tensor, deterministic: bool = True) -> th.Tensor:
        return self._predict(observation, deterministic=deterministic)

    def _predict(self, observation: PyTorchObs, deterministic: bool = True) -> th.Tensor:
        """Action from an empty history (what the stateless SB3 API can ask for)."""
        assert isinstance(observation, th.Tensor)
        obs = self.flatten_obs(observation)
        return self.act(obs, self.initial_state(obs.shape[0]))

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: RNNStates | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, RNNStates]:
        """
        Get the policy action from an observation and the recurrent state, and the advanced state.

        :param observation: The input observation (one env or a batch of envs)
        :param state: The state returned by the previous call (``None``: empty history)
        :param episode_start: Where a new episode starts (the state is reset there before acting)
        :param deterministic: Unused: the actor is deterministic (exploration noise is added by the
            algorithm while collecting)
        :return: The action, and the state after consuming (observation, action)
        """
        self.set_training_mode(False)
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        assert isinstance(obs_tensor, th.Tensor)
        obs = self.flatten_obs(obs_tensor)
        n_envs = obs.shape[0]
        with th.no_grad():
            if state is None:
                states = self.initial_state(n_envs)
            else:
                states = tuple(th.as_tensor(np.asarray(s), dtype=th.float32, device=self.device) for s in state)
            if episode_start is not None:
                states = self.reset_states(states, th.as_tensor(np.asarray(episode_start), device=self.device))
            scaled_action = self.act(obs, states)
            states = self.advance(obs, scaled_action, states)
        actions = self.unscale_action(scaled_action.cpu().numpy().reshape((-1, *self.action_space.shape)))
        if not vectorized_env:
            actions = actions.squeeze(axis=0)
        return actions, tuple(s.cpu().numpy() for s in states)
