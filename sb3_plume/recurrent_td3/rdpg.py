"""RDPG: recurrent DDPG, as a configuration of RecurrentTD3 (as SB3 builds DDPG from TD3)."""

from __future__ import annotations

from typing import Any

import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.type_aliases import GymEnv, Schedule

from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy
from sb3_plume.recurrent_td3.recurrent_td3 import RecurrentTD3


class RDPG(RecurrentTD3):
    """
    Recurrent Deterministic Policy Gradient: one recurrent critic, no target policy smoothing and
    an actor update after every critic update.

    Heess et al. 2015, "Memory-based control with recurrent neural networks",
    https://arxiv.org/abs/1512.04455 — here with the two-branch networks of
    "Robotic Odor Source Localization via End-to-End Recurrent Deep Reinforcement Learning".

    :param policy: The policy model to use (``"MlpLstmPolicy"`` or a ``RecurrentTD3Policy`` subclass)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Learning rate for Adam; it can be a function of the progress remaining
    :param buffer_size: Size of the replay buffer, in transitions
    :param learning_starts: How many env steps to collect with random actions before learning starts
    :param batch_size: Number of whole episodes per gradient update
    :param tau: The soft update coefficient ("Polyak update", between 0 and 1)
    :param gamma: The discount factor
    :param train_freq: Update the model every ``train_freq`` steps, or e.g. ``(1, "episode")``
    :param gradient_steps: How many gradient steps to do after each rollout
    :param action_noise: The action noise, in scaled action units
    :param replay_buffer_class: Replay buffer class; must be an ``EpisodicReplayBuffer``
    :param replay_buffer_kwargs: Keyword arguments to pass to the replay buffer on creation
    :param max_grad_norm: Clip the gradient norm of actor and critic to this value (``None``: no clip)
    :param reuse_critic_memory: Let the actor loss read the critic memory of the critic update's pass
        instead of recomputing it after the critic step (one RNN pass fewer per update)
    :param actor_regularization: Weight of a penalty on the squared pre-tanh actions in the actor loss
        (0: none, the paper). A saturated tanh has no gradient, so an actor pushed to +-1 early stays
        there; on the plume task that is circling in place (``research/configs/rtd3_fast.yml`` uses 1e-3)
    :param sequence_length: ``None``: whole episodes; W: training windows of at most W loss steps
        (see ``RecurrentTD3``)
    :param burn_in: Steps replayed before each window without loss (with ``sequence_length``)
    :param reward_scale: Rewards are multiplied by this in the critic targets
    :param gradient_steps_per_episode: If set, gradient steps per finished episode (see ``RecurrentTD3``)
    :param autocast_dtype: ``None``, ``"bfloat16"``, ``"float16"`` (CUDA) or ``"auto"`` (bf16 where native, see
        ``RecurrentTD3``): mixed precision for the recurrent passes
    :param autocast_heads: With ``autocast_dtype``, the MLP heads of the update under autocast too (see
        ``RecurrentTD3``)
    :param n_step: Critic targets over n steps (see ``RecurrentTD3``); 1: one-step TD
    :param stats_window_size: Window size for the rollout logging, in episodes
    :param tensorboard_log: The log location for TensorBoard (if None, no logging)
    :param policy_kwargs: Additional arguments to be passed to the policy on creation
    :param verbose: Verbosity level: 0 for no output, 1 for info messages, 2 for debug messages
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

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
        max_grad_norm: float | None = 10.0,
        reuse_critic_memory: bool = False,
        actor_regularization: float = 0.0,
        sequence_length: int | None = None,
        burn_in: int = 0,
        reward_scale: float = 1.0,
        gradient_steps_per_episode: float | None = None,
        autocast_dtype: str | None = None,
        autocast_heads: bool = False,
        n_step: int = 1,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        super().__init__(
            policy,
            env,
            learning_rate=learning_rate,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            batch_size=batch_size,
            tau=tau,
            gamma=gamma,
            train_freq=train_freq,
            gradient_steps=gradient_steps,
            action_noise=action_noise,
            replay_buffer_class=replay_buffer_class,
            replay_buffer_kwargs=replay_buffer_kwargs,
            policy_delay=1,
            target_policy_noise=0.0,
            target_noise_clip=0.0,
            max_grad_norm=max_grad_norm,
            reuse_critic_memory=reuse_critic_memory,
            actor_regularization=actor_regularization,
            sequence_length=sequence_length,
            burn_in=burn_in,
            reward_scale=reward_scale,
            gradient_steps_per_episode=gradient_steps_per_episode,
            autocast_dtype=autocast_dtype,
            autocast_heads=autocast_heads,
            n_step=n_step,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            policy_kwargs=policy_kwargs,
            verbose=verbose,
            seed=seed,
            device=device,
            _init_setup_model=False,
        )
        if "n_critics" not in self.policy_kwargs:
            # A copy: SB3 keeps the caller's dict, which may be shared with other models (e.g. a RecurrentTD3).
            self.policy_kwargs = {**self.policy_kwargs, "n_critics": 1}
        if _init_setup_model:
            self._setup_model()
