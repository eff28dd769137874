"""RecurrentTD3: TD3 with LSTM (or GRU) actor and critics trained on replayed episodes or windows of them."""

from __future__ import annotations

import io
import math
import numbers
import pathlib
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import TD3
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule, TrainFreq, TrainFrequencyUnit
from stable_baselines3.common.utils import polyak_update

from sb3_plume.recurrent_td3.buffers import EpisodicReplayBuffer
from sb3_plume.recurrent_td3.collection import RecurrentCollection
from sb3_plume.recurrent_td3.policies import MlpLstmPolicy
from sb3_plume.recurrent_td3.precision import UpdatePrecision, parse_autocast
from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy
from sb3_plume.recurrent_td3.targets import mix_monte_carlo
from sb3_plume.recurrent_td3.type_aliases import EpisodicReplayBufferSamples, TorchRNNStates

SelfRecurrentTD3 = TypeVar("SelfRecurrentTD3", bound="RecurrentTD3")


class RecurrentTD3(RecurrentCollection, TD3):
    """
    Recurrent Twin Delayed DDPG: TD3 whose actor and twin critics read the history through an LSTM.

    "Robotic Odor Source Localization via End-to-End Recurrent Deep Reinforcement Learning" (Algorithm 1, Fig. 3),
    on top of TD3 (Fujimoto et al. 2018, https://arxiv.org/abs/1802.09477) and RDPG (Heess et al. 2015,
    https://arxiv.org/abs/1512.04455); windows after a burn-in as R2D2 (Kapturowski et al. 2019); mixed Monte-Carlo
    targets as Ostrovski et al. 2017 (https://arxiv.org/abs/1703.01310). Whole episodes are replayed from a zero
    memory (as LSTM-TD3 and pomdp-baselines do), or windows of them; losses are averaged over the real loss steps
    (no padding, no burn-in); the memory reads past observations and past actions. The networks, the asymmetric
    critic, the actor's learning-rate scale and gradient clipping are the policy's (``RecurrentTD3Policy``).
    The paper's settings: ``gamma=0.9``, ``tau=0.01``, ``policy_delay=1``, ``target_policy_noise=target_noise_clip=
    0.111`` and ``NormalActionNoise(0, 0.111)`` (sigma = c = 10 deg of a +-90 deg heading range, scaled).

    :param policy: The policy model to use (``"MlpLstmPolicy"`` or a ``RecurrentTD3Policy`` subclass)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Learning rate for Adam (the actor's times the policy's ``actor_lr_scale``); it can be a
        function of the progress remaining
    :param buffer_size: Size of the replay buffer, in transitions
    :param learning_starts: How many env steps to collect with random actions before learning starts
    :param batch_size: Number of sequences (whole episodes, or windows with ``sequence_length``) per update
    :param tau: The soft update coefficient ("Polyak update", between 0 and 1)
    :param gamma: The discount factor
    :param train_freq: Update the model every ``train_freq`` steps, or e.g. ``(1, "episode")`` (Algorithm 1); with
        several envs SB3 allows step units only, e.g. ``(16, "step")``
    :param gradient_steps: How many gradient steps to do after each rollout (``-1``: as many as env steps)
    :param action_noise: The action noise, in scaled action units (the paper's Gaussian sigma)
    :param replay_buffer_class: Replay buffer class; must be an ``EpisodicReplayBuffer``
    :param replay_buffer_kwargs: Keyword arguments to pass to the replay buffer on creation
    :param policy_delay: The actor and targets are updated once every ``policy_delay`` critic updates
    :param target_policy_noise: Standard deviation of the target policy smoothing noise
    :param target_noise_clip: Limit for the absolute value of the target policy smoothing noise
    :param reuse_critic_memory: Let the actor loss read Q1's memory from the critic update's pass (before that
        critic step) instead of recomputing it with the updated critic: one RNN pass fewer per update
    :param actor_regularization: Weight of a penalty on the squared pre-tanh actions in the actor loss (0: none,
        the paper): a saturated tanh has no gradient, so an actor pushed to +-1 early stays there
    :param sequence_length: ``None``: replay whole episodes (the paper). W: windows of at most W loss steps, drawn
        so that every stored transition is equally likely to be trained on (``EpisodicReplayBuffer``)
    :param burn_in: With ``sequence_length``: steps replayed before each window without loss, to warm the memory up
    :param gradient_steps_per_episode: If set, the gradient steps after each rollout are this ratio times the
        episodes it finished (fractions carried over), whatever ``gradient_steps`` says: Algorithm 1's one update
        per episode (1.0) with several envs and a step-based ``train_freq``
    :param autocast: Mixed precision of the update's recurrent passes, the bulk of its cost (``precision.py``):
        ``None`` (fp32), ``"bfloat16"``, ``"float16"`` (CUDA, with a gradient scaler) or ``"auto"`` (bf16 where the
        device computes it natively, else fp32, decided again where the model is loaded); the suffix ``"+heads"``
        (e.g. ``"auto+heads"``) puts the update's MLP heads under autocast too. Weights, optimizer states, targets,
        losses and acting stay fp32
    :param monte_carlo_weight: beta in [0, 1]: critic targets (1 - beta) y_t + beta G_t, G_t the return of the
        replayed episode from step t, where it ended in a terminal state (``targets.py``); needs unnormalised
        rewards. 0: TD targets only
    :param critic_warmup_steps: The model's first this many updates train the critics only (actor and its target
        frozen), so a fresh critic's noisy gradient cannot undo a pretrained actor; counted by the model's
        ``_n_updates``, which a new model starts at 0: every curriculum stage and every ``--init-from`` call of
        ``sb3_plume train`` builds one, and warms its critics up again
    :param stats_window_size: Window size for the rollout logging, in episodes
    :param tensorboard_log: The log location for TensorBoard (if None, no logging)
    :param policy_kwargs: Additional arguments to be passed to the policy on creation (e.g.
        ``dict(rnn_type="gru", privileged_state_dim=7, actor_lr_scale=0.1)``)
    :param verbose: Verbosity level: 0 for no output, 1 for info messages, 2 for debug messages
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpLstmPolicy": MlpLstmPolicy}
    policy: RecurrentTD3Policy
    replay_buffer: EpisodicReplayBuffer  # type: ignore[assignment]
    precision: UpdatePrecision

    def __init__(
        self,
        policy: str | type[RecurrentTD3Policy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 1e-3,
        buffer_size: int = 1_000_000,
        learning_starts: int = 100,
        batch_size: int = 32,
        tau: float = 0.01,
        gamma: float = 0.99,
        train_freq: int | tuple[int, str] = (1, "episode"),
        gradient_steps: int = 1,
        action_noise: ActionNoise | None = None,
        replay_buffer_class: type[ReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        policy_delay: int = 2,
        target_policy_noise: float = 0.2,
        target_noise_clip: float = 0.5,
        reuse_critic_memory: bool = False,
        actor_regularization: float = 0.0,
        sequence_length: int | None = None,
        burn_in: int = 0,
        gradient_steps_per_episode: float | None = None,
        autocast: str | None = None,
        monte_carlo_weight: float = 0.0,
        critic_warmup_steps: int = 0,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        # TD3.__init__ would assert on the action space; call its parent and let _setup_model raise a clear error.
        OffPolicyAlgorithm.__init__(
            self, policy, env, learning_rate, buffer_size, learning_starts, batch_size, tau, gamma, train_freq,
            gradient_steps, action_noise=action_noise, replay_buffer_class=replay_buffer_class or EpisodicReplayBuffer,
            replay_buffer_kwargs=replay_buffer_kwargs, policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size, tensorboard_log=tensorboard_log, verbose=verbose, device=device,
            seed=seed, sde_support=False, support_multi_env=True,
        )
        self.policy_delay = policy_delay
        self.target_policy_noise = target_policy_noise
        self.target_noise_clip = target_noise_clip
        self.reuse_critic_memory = reuse_critic_memory
        self.actor_regularization = actor_regularization
        self.sequence_length = sequence_length
        self.burn_in = burn_in
        self.gradient_steps_per_episode = gradient_steps_per_episode
        self.autocast = autocast
        self.monte_carlo_weight = monte_carlo_weight
        self.critic_warmup_steps = critic_warmup_steps
        # Episodes counted at the last train() call and the fraction of a gradient step carried over.
        self._episodes_at_last_train: int | None = None
        self._gradient_step_debt = 0.0
        # Online actor memory of each training env, advanced with the executed actions.
        self._last_rnn_states: TorchRNNStates | None = None
        # Privileged state of each training env's current observation (asymmetric critic), (n_envs, K).
        self._last_states: np.ndarray | None = None
        # During a warm-up (num_timesteps < learning_starts) act with the policy and its noise, not at random: set
        # by a curriculum stage that continues a trained policy (CurriculumOptions.stage_warmup "policy").
        self.warmup_acts_with_policy = False
        if _init_setup_model:
            self._setup_model()

    def _check_arguments(self) -> None:
        """``ValueError`` naming the first bad argument and what it accepts."""
        name = type(self).__name__
        if not isinstance(self.action_space, spaces.Box):
            raise ValueError(f"{name} needs a Box (continuous) action space, not {self.action_space}")
        if not issubclass(self.policy_class, RecurrentTD3Policy):
            raise ValueError(f"{name} needs a RecurrentTD3Policy (e.g. 'MlpLstmPolicy'), "
                             f"not {self.policy_class.__name__}")  # fmt: skip
        if self.replay_buffer_class is None or not issubclass(self.replay_buffer_class, EpisodicReplayBuffer):
            raise ValueError(f"{name} needs an EpisodicReplayBuffer replay buffer class")
        if not (self.actor_regularization >= 0.0):
            raise ValueError(f"actor_regularization={self.actor_regularization!r} must be >= 0")
        steps = self.gradient_steps_per_episode
        if steps is not None and not (steps > 0.0):
            raise ValueError(f"gradient_steps_per_episode={steps!r} must be None or > 0")
        beta = self.monte_carlo_weight
        if isinstance(beta, bool) or not (isinstance(beta, numbers.Real) and 0.0 <= beta <= 1.0):
            raise ValueError(f"monte_carlo_weight={beta!r} must be a number in [0, 1]")
        warmup = self.critic_warmup_steps
        if not (isinstance(warmup, numbers.Real) and math.isfinite(warmup) and int(warmup) == warmup and warmup >= 0):
            raise ValueError(f"critic_warmup_steps={warmup!r} must be an integer >= 0")
        parse_autocast(self.autocast)
        assert isinstance(self.train_freq, TrainFreq)
        if self.n_envs > 1 and self.train_freq.unit == TrainFrequencyUnit.EPISODE:
            raise ValueError("SB3 only supports step-based train_freq with several envs: pass e.g. "
                             "train_freq=(200, 'step') and a matching gradient_steps (or gradient_steps_per_episode)")

    def _setup_model(self) -> None:
        self._convert_train_freq()
        self._check_arguments()
        self.critic_warmup_steps = int(self.critic_warmup_steps)
        # The buffer replays what the algorithm trains on: windows, privileged states, returns for the targets.
        if self.sequence_length is not None or self.burn_in:
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "sequence_length": self.sequence_length,
                                         "burn_in": self.burn_in}
        if self.privileged_state_dim:
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "privileged_state_dim": self.privileged_state_dim}
        if self.monte_carlo_weight > 0:
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "return_discount": self.gamma}
        self.precision = UpdatePrecision(self.autocast, self.device)
        super()._setup_model()

    # --- training ------------------------------------------------------------------------------

    def _update_learning_rate(self, optimizers: list[th.optim.Optimizer] | th.optim.Optimizer) -> None:
        # SB3's version gives every optimizer the same lr; the actor's keeps the policy's scale.
        learning_rate = self.lr_schedule(self._current_progress_remaining)
        self.logger.record("train/learning_rate", learning_rate)
        for optimizer in optimizers if isinstance(optimizers, list) else [optimizers]:
            scale = self.policy.actor_lr_scale if optimizer is self.actor.optimizer else 1.0
            for group in optimizer.param_groups:
                group["lr"] = learning_rate * scale

    @staticmethod
    def _time_major(data: EpisodicReplayBufferSamples) -> EpisodicReplayBufferSamples:
        """(N, L, ·) -> (L, N, ·), the layout of the networks' RNNs (one cheap copy of the small inputs)."""
        return EpisodicReplayBufferSamples(*(None if tensor is None else tensor.transpose(0, 1).contiguous()
                                             for tensor in data))

    @staticmethod
    def _critic_input(observations: th.Tensor, states: th.Tensor) -> th.Tensor:
        """What the critics' branch 1 reads besides the action: o_t, and the privileged state s_t if any."""
        return observations if states.shape[-1] == 0 else th.cat([observations, states], dim=-1)

    def _critic_targets(self, data: EpisodicReplayBufferSamples) -> th.Tensor:
        """y_t = r_t + gamma (1 - d_t) min_j Q'_j(o_{t+1}, h_{t+1}, a~), a~ = mu'(o_{t+1}, h_{t+1}) + clipped noise,
        mixed with the Monte-Carlo return where ``monte_carlo_weight`` > 0."""
        fp32, precision = self.precision.fp32_memory, self.precision
        with th.no_grad():
            # One pass per target memory: index t + 1 of the sequence is h_{t+1} (it includes step t).
            with precision.rnn():
                next_memory = self.actor_target.memory_sequence(data.observations, data.actions, fp32)[1:]
                critic_memories = self.critic_target.memory_sequences(data.observations, data.actions, fp32)
            with precision.heads():
                next_actions = self.actor_target(data.next_observations, next_memory).float()
            if self.target_policy_noise > 0:
                noise = th.randn_like(next_actions) * self.target_policy_noise
                next_actions = next_actions + noise.clamp(-self.target_noise_clip, self.target_noise_clip)
            next_actions = next_actions.clamp(-1, 1)
            next_input = self._critic_input(data.next_observations, data.next_states)
            with precision.heads():
                next_q = [q.float() for q in self.critic_target(next_input, next_actions,
                                                                [m[1:] for m in critic_memories])]
            next_q_min = th.stack(next_q).min(dim=0).values
            targets = data.rewards + (1 - data.dones) * self.gamma * next_q_min
        if self.monte_carlo_weight > 0:
            targets = mix_monte_carlo(targets, data, self.monte_carlo_weight)
        return targets

    def _step(self, optimizer: th.optim.Optimizer, module: th.nn.Module, loss: th.Tensor) -> float:
        """One optimizer step with the policy's gradient clipping; returns the gradient norm before clipping."""
        return self.precision.step(optimizer, module, loss, self.policy.max_grad_norm)

    def _n_gradient_steps(self, gradient_steps: int) -> int:
        """``gradient_steps``, or ``gradient_steps_per_episode`` times the episodes finished since the last call."""
        if self.gradient_steps_per_episode is None:
            return gradient_steps
        if self._episodes_at_last_train is None or self._episodes_at_last_train > self._episode_num:
            # First call (or counters reset): the episodes before it were collected without updates.
            self._episodes_at_last_train = self._episode_num - 1 if self._episode_num > 0 else 0
        self._gradient_step_debt += self.gradient_steps_per_episode * (self._episode_num - self._episodes_at_last_train)
        self._episodes_at_last_train = self._episode_num
        n_steps = int(self._gradient_step_debt)
        self._gradient_step_debt -= n_steps
        return n_steps

    def train(self, gradient_steps: int, batch_size: int = 32) -> None:
        if self.replay_buffer.n_episodes == 0:
            return  # several envs with a step-based train_freq: no episode may have finished yet
        gradient_steps = self._n_gradient_steps(gradient_steps)
        if gradient_steps == 0:
            return
        self.precision.check_device()
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        precision, fp32 = self.precision, self.precision.fp32_memory
        actor_losses, critic_losses, critic_norms, actor_norms, pre_action_sizes = [], [], [], [], []
        for _ in range(gradient_steps):
            self._n_updates += 1
            data = self._time_major(self.replay_buffer.sample(batch_size, env=self._vec_normalize_env))
            # Losses are averaged over loss steps only; padding and burn-in contribute nothing.
            n_real_steps = data.mask.sum()
            target_q = self._critic_targets(data)

            # Critic loss. Q_j(o_t, h_t, a_t): index t of each memory sequence summarises steps < t.
            with precision.rnn():
                memories = [m[:-1] for m in self.critic.memory_sequences(data.observations, data.actions, fp32)]
            critic_input = self._critic_input(data.observations, data.states)
            with precision.heads():
                current_q = [q.float() for q in self.critic(critic_input, data.actions, memories)]
            critic_loss = sum(((q - target_q) ** 2 * data.mask).sum() for q in current_q) / n_real_steps
            assert isinstance(critic_loss, th.Tensor)
            critic_losses.append(critic_loss.item())
            critic_norms.append(self._step(self.critic.optimizer, self.critic, critic_loss))

            # Delayed actor loss; during the critic warm-up the actor and its target stay, the critic target follows.
            actor_turn = self._n_updates % self.policy_delay == 0
            if actor_turn and self._n_updates > self.critic_warmup_steps:
                with precision.rnn():
                    actor_memory = self.actor.memory_sequence(data.observations, data.actions, fp32)[:-1]
                with precision.heads():
                    pre_actions = self.actor.pre_activation(data.observations, actor_memory).float()
                actions = th.tanh(pre_actions)
                # The critic memory reads replayed (o, a) only, never the actor's output, so it enters the actor
                # loss detached: the actor loss cannot train the critic's RNN.
                if self.reuse_critic_memory:
                    q1_memory = memories[0].detach()  # from the pass before this critic step: one RNN pass fewer
                else:
                    with th.no_grad(), precision.rnn():
                        q1_memory = self.critic.first_memory_sequence(data.observations, data.actions, fp32)[:-1]
                # Frozen critic: gradients reach the actions only, none is computed for critic weights.
                self.critic.requires_grad_(False)
                with precision.heads():
                    q1 = self.critic.q1_forward(critic_input, actions, q1_memory).float()
                self.critic.requires_grad_(True)
                actor_loss = -(q1 * data.mask).sum() / n_real_steps
                if self.actor_regularization > 0:
                    # Keeps the actor off the flat ends of its tanh, where its gradient vanishes for good.
                    penalty = ((pre_actions**2).sum(dim=-1) * data.mask).sum() / n_real_steps
                    actor_loss = actor_loss + self.actor_regularization * penalty
                pre_action_sizes.append(pre_actions.detach().abs().mean().item())
                actor_losses.append(actor_loss.item())
                actor_norms.append(self._step(self.actor.optimizer, self.actor, actor_loss))
                polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
            if actor_turn:
                polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
            self.precision.end_update()

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/critic_loss", np.mean(critic_losses))
        self.logger.record("train/critic_grad_norm", np.mean(critic_norms))
        if actor_losses:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
            self.logger.record("train/actor_grad_norm", np.mean(actor_norms))
            self.logger.record("train/actor_pre_tanh_abs", np.mean(pre_action_sizes))

    # --- saving --------------------------------------------------------------------------------

    def load_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase, truncate_last_traj: bool = True) -> None:
        """Load a replay buffer from a pickle file (only from a trusted source: pickles run code).

        :param path: Path to the pickled replay buffer
        :param truncate_last_traj: Close the episodes that were running when the buffer was saved (``False`` only
            if the env continues those very episodes)
        """
        super().load_replay_buffer(path, truncate_last_traj)
        if not isinstance(self.replay_buffer, EpisodicReplayBuffer):
            raise ValueError("RecurrentTD3 needs an EpisodicReplayBuffer")
        if truncate_last_traj:
            self.replay_buffer.truncate_last_trajectory()

    def learn(
        self: SelfRecurrentTD3,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "RecurrentTD3",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfRecurrentTD3:
        return super().learn(total_timesteps=total_timesteps, callback=callback, log_interval=log_interval,
                             tb_log_name=tb_log_name, reset_num_timesteps=reset_num_timesteps,
                             progress_bar=progress_bar)

    def _excluded_save_params(self) -> list[str]:
        # The live memory belongs to the running episodes, not to the model (as in sb3-contrib); the precision
        # contexts are rebuilt from ``autocast`` on the machine that loads the model.
        return [*super()._excluded_save_params(), "_last_rnn_states", "_last_states", "precision"]
