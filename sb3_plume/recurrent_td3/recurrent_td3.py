"""RecurrentTD3: TD3 with LSTM (or GRU) actor and critics trained on whole episodes."""

from __future__ import annotations

import contextlib
import copy
import functools
import io
import math
import numbers
import pathlib
import warnings
from collections.abc import Iterable
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import TD3
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.save_util import load_from_zip_file
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback, Schedule, TrainFreq, TrainFrequencyUnit
from stable_baselines3.common.utils import polyak_update

from sb3_plume.recurrent_td3.buffers import EpisodicReplayBuffer, concat_samples, privileged_states
from sb3_plume.recurrent_td3.policies import MlpLstmPolicy
from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy
from sb3_plume.recurrent_td3.type_aliases import Demonstration, EpisodicReplayBufferSamples, TorchRNNStates

SelfRecurrentTD3 = TypeVar("SelfRecurrentTD3", bound="RecurrentTD3")

#: What ``anchor_to`` may name: the frozen actor of ``set_anchor_policy``, or a teacher's labels in the
#: privileged state.
ANCHOR_TARGETS = ("policy", "teacher")
#: Accepted ``autocast_dtype`` values and their torch dtypes ("auto" is resolved per machine, see below).
AUTOCAST_DTYPES: dict[str | None, th.dtype | None] = {None: None, "bfloat16": th.bfloat16, "float16": th.float16,
                                                      "auto": None}


@functools.cache
def _native_bfloat16(device_type: str) -> bool:
    if device_type == "cuda":
        return bool(th.cuda.is_available() and th.cuda.is_bf16_supported())
    if device_type == "cpu":
        cpu = getattr(th, "cpu", None)
        checks = [getattr(cpu, name, None) for name in ("_is_amx_tile_supported", "_is_avx512_bf16_supported")]
        return any(bool(check()) for check in checks if check is not None)
    return False


def native_bfloat16(device: th.device | str) -> bool:
    """Whether ``device`` computes bf16 natively: a CUDA GPU that supports it, or a CPU with AMX or AVX-512-BF16.

    Elsewhere (e.g. an AVX2-only CPU) torch emulates bf16, and a bf16 LSTM update runs several times slower than
    fp32 (6.75x for a DAgger fitting step on a 2-core AVX2 EPYC, ``results/benchmarks.md``), where native bf16
    halves it.
    """
    return _native_bfloat16(th.device(device).type)


def resolve_autocast_dtype(requested: str | None, device: th.device | str) -> str | None:
    """The autocast dtype an update uses: ``"auto"`` is ``"bfloat16"`` where :func:`native_bfloat16`, else None."""
    if requested == "auto":
        return "bfloat16" if native_bfloat16(device) else None
    return requested


class RecurrentTD3(TD3):
    """
    Recurrent Twin Delayed DDPG: TD3 whose actor and twin critics read the history through an LSTM.

    "Robotic Odor Source Localization via End-to-End Recurrent Deep Reinforcement
    Learning" (Algorithm 1, Fig. 3), on top of TD3 (Fujimoto et al. 2018,
    https://arxiv.org/abs/1802.09477) and RDPG (Heess et al. 2015, https://arxiv.org/abs/1512.04455).
    Whole episodes are replayed from a zero memory (as LSTM-TD3 and pomdp-baselines do), or training
    windows after a burn-in (``sequence_length``, ``burn_in``); losses are averaged over the real loss
    steps (no padding, no burn-in), and the memory reads past observations and past actions. A starting
    point for a new POMDP is ``POMDP_PRESET`` in ``examples/recurrent_td3_masked_pendulum.py``.

    Defaults are SB3-like; the paper's settings are ``gamma=0.9``, ``tau=0.01`` (its ρ = 0.99),
    ``policy_delay=1``, ``target_policy_noise=target_noise_clip=0.111`` and
    ``NormalActionNoise(0, 0.111)`` (σ = c = 10° of a ±90° heading range, in SB3's scaled units).

    :param policy: The policy model to use (``"MlpLstmPolicy"`` or a ``RecurrentTD3Policy`` subclass)
    :param env: The environment to learn from (if registered in Gym, can be str)
    :param learning_rate: Learning rate for Adam, the same for actor and critics (the actor's times
        ``actor_lr_scale``); it can be a function of the progress remaining
    :param buffer_size: Size of the replay buffer, in transitions
    :param learning_starts: How many env steps to collect with random actions before learning starts
    :param batch_size: Number of whole episodes per gradient update
    :param tau: The soft update coefficient ("Polyak update", between 0 and 1)
    :param gamma: The discount factor
    :param train_freq: Update the model every ``train_freq`` steps, or pass a tuple such as
        ``(1, "episode")`` (Algorithm 1: one update per collected episode). With several envs SB3
        only allows step units, e.g. ``(200, "step")``
    :param gradient_steps: How many gradient steps to do after each rollout (``-1``: as many as env steps)
    :param action_noise: The action noise, in scaled action units (the paper's Gaussian σ)
    :param replay_buffer_class: Replay buffer class; must be an ``EpisodicReplayBuffer``
    :param replay_buffer_kwargs: Keyword arguments to pass to the replay buffer on creation
    :param policy_delay: The actor and targets are updated once every ``policy_delay`` critic updates
    :param target_policy_noise: Standard deviation of the target policy smoothing noise
    :param target_noise_clip: Limit for the absolute value of the target policy smoothing noise
    :param max_grad_norm: Clip the gradient norm of actor and critics to this value (``None``: no clip);
        recurrent gradients through long episodes can explode
    :param reuse_critic_memory: Let the actor loss read Q1's memory from the critic update's pass,
        computed before that critic step, instead of recomputing it with the updated critic (one
        RNN pass fewer per update; the actor then sees a memory one critic step old)
    :param actor_regularization: Weight of a penalty on the squared pre-tanh actions in the actor loss
        (0: none, the paper). A saturated tanh has no gradient, so an actor pushed to +-1 early stays
        there; on the plume task that is circling in place (``research/configs/rtd3_fast.yml`` uses 1e-3)
    :param sequence_length: ``None``: replay whole episodes from their zero memory (the paper,
        pomdp-baselines). An integer W: replay training windows of at most W loss steps, drawn so that
        every stored transition is equally likely to be trained on (see ``EpisodicReplayBuffer``);
        ``batch_size`` then counts windows
    :param burn_in: With ``sequence_length``: steps replayed before each window, without loss, to
        warm up the memory (from the episode's zero state where the window starts near it)
    :param reward_scale: Rewards are multiplied by this in the critic targets (values of order 1
        keep the critic's gradients of order 1; the plume task's +-100 events make them ~1e3)
    :param gradient_steps_per_episode: If set, the number of gradient steps after each rollout is
        this ratio times the episodes finished in the rollout (fractions carried over), whatever
        ``gradient_steps`` says. With several envs and a step-based ``train_freq`` this keeps
        Algorithm 1's "one update per collected episode" (1.0) or any other stated ratio
    :param autocast_dtype: ``None`` (fp32), ``"bfloat16"`` (CPU or CUDA), ``"float16"`` (CUDA, with a
        gradient scaler) or ``"auto"`` (bf16 where the device computes it natively, else fp32; decided again
        on the machine that loads the model): mixed precision for the recurrent passes of the update, the
        bulk of its cost. Explicit ``"bfloat16"`` on a CPU without AMX or AVX-512-BF16 warns: there it is
        emulated and slower than fp32. Master weights, optimizer states, the MLP heads, targets and losses
        stay fp32, and acting stays fp32, so a model trained with it saves, loads and predicts as any other
    :param autocast_heads: With ``autocast_dtype``, run the MLP heads of the update (the Linear layers
        of actor and critics, their targets included) under autocast as well; their outputs come back
        fp32 before targets and losses are formed. The heads are about a third of an update's time on
        CPU, so this makes updates faster still (``results/benchmarks.md``); it changes numerics, and
        ``docs/training.md`` shows its learning probe. The memory features then stay in the autocast
        dtype between the RNNs and the heads (the same values without two casts per tensor)
    :param demonstration_fraction: Share of every batch drawn from the demonstrations stored with
        :meth:`add_demonstrations` (0: none; RLPD samples half and half, DDPGfD keeps demonstrations in
        the replay). Without demonstrations stored, batches come from the replay buffer alone
    :param bc_weight: Weight of a behaviour-cloning term on the demonstration part of each batch (the
        squared distance between the actor's and the expert's actions), TD3+BC style: with it the Q term
        of the actor loss is divided by the batch's mean |Q| (so 0.4 is TD3+BC's alpha = 2.5). 0: none
    :param demonstration_buffer_size: Capacity of the demonstration buffer, in transitions (the oldest
        demonstrations are overwritten beyond it)
    :param actor_lr_scale: The actor's learning rate is ``learning_rate`` times this (1: the same as the
        critics'). Below 1 when fine-tuning a pretrained actor (e.g. one taught by DAgger), so the critic
        can catch up before the actor moves far
    :param critic_warmup_steps: The model's first this many updates train the critics only (actor and
        actor target frozen): a fresh critic's gradient is noise, and following it would undo a pretrained
        actor. Counted over the model's life (``_n_updates``, pretraining updates included), so later
        stages of a curriculum are not warmed up again
    :param anchor_weight: Weight of a term that keeps the actor near an anchor policy on every replayed loss step:
        the squared distance between its action and the anchor's (the actor as :meth:`set_anchor_policy` froze it,
        e.g. one taught by DAgger), TD3+BC style, so with it the Q term is divided by the batch's mean |Q|. RL
        fine-tuning of an imitation agent: the actor follows the critic where the critic's gradient is stronger
        than the pull back to what it was taught. 0: none
    :param anchor_decay_steps: The anchor's weight falls linearly from ``anchor_weight`` to 0 over this many actor
        updates after the critic warm-up (0: it stays at ``anchor_weight``); from then on the actor loss is TD3's
        own (Adam makes the step sizes of the normalised and the plain Q term alike)
    :param anchor_to: What the anchor term pulls the actor towards: ``"policy"``, the frozen actor of
        :meth:`set_anchor_policy`; ``"teacher"``, a teacher's action at each replayed step, read from the last
        ``action_dim`` components of the privileged state (the env's ``teacher`` option appends a hand-coded
        navigator's action there, :mod:`sb3_plume.envs.teacher_labels`): DAgger's labels as the anchor of RL, so
        the actor is pulled towards the navigator rather than towards the student it started from
    :param n_step: Critic targets over n steps: y_t = sum_{k<m} gamma^k r_{t+k} + gamma^m Q'(o_{t+m}, h_{t+m}), with
        m = min(n, steps left in the replayed sequence), cut at the episode's end (no bootstrap after a terminal
        step) and at the end of the training window (where the window's last next-memory is the bootstrap). 1:
        one-step TD (the paper)
    :param monte_carlo_weight: beta in [0, 1]: critic targets (1 - beta) y_t + beta s G_t, where y_t is the TD target
        above and G_t the Monte-Carlo return of the replayed episode from step t to its end (mixed Monte Carlo,
        Ostrovski et al. 2017), on the steps of episodes that ended in a terminal state (others keep y_t). Credit
        for the episode's outcome then reaches every step at once rather than one bootstrap per update, at the
        price of the behaviour policy's exploration in G_t. Needs unnormalised rewards. 0: TD targets only
    :param stats_window_size: Window size for the rollout logging, in episodes
    :param tensorboard_log: The log location for TensorBoard (if None, no logging)
    :param policy_kwargs: Additional arguments to be passed to the policy on creation
        (e.g. ``dict(rnn_type="gru", rnn_hidden_size=64)``; ``privileged_state_dim=K`` for an asymmetric critic
        that also reads the env's ``info["privileged_state"]``, see ``RecurrentTD3Policy``)
    :param verbose: Verbosity level: 0 for no output, 1 for info messages, 2 for debug messages
    :param seed: Seed for the pseudo random generators
    :param device: Device (cpu, cuda, ...) on which the code should be run
    :param _init_setup_model: Whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MlpLstmPolicy": MlpLstmPolicy}
    policy: RecurrentTD3Policy
    replay_buffer: EpisodicReplayBuffer  # type: ignore[assignment]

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
        max_grad_norm: float | None = 10.0,
        reuse_critic_memory: bool = False,
        actor_regularization: float = 0.0,
        sequence_length: int | None = None,
        burn_in: int = 0,
        reward_scale: float = 1.0,
        gradient_steps_per_episode: float | None = None,
        autocast_dtype: str | None = None,
        autocast_heads: bool = False,
        demonstration_fraction: float = 0.0,
        bc_weight: float = 0.0,
        demonstration_buffer_size: int = 200_000,
        actor_lr_scale: float = 1.0,
        critic_warmup_steps: int = 0,
        anchor_weight: float = 0.0,
        anchor_decay_steps: int = 0,
        anchor_to: str = "policy",
        n_step: int = 1,
        monte_carlo_weight: float = 0.0,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        # TD3.__init__ would assert on the action space; call its parent and raise a clear
        # ValueError from _setup_model instead.
        OffPolicyAlgorithm.__init__(
            self,
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau,
            gamma,
            train_freq,
            gradient_steps,
            action_noise=action_noise,
            replay_buffer_class=replay_buffer_class or EpisodicReplayBuffer,
            replay_buffer_kwargs=replay_buffer_kwargs,
            policy_kwargs=policy_kwargs,
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            seed=seed,
            sde_support=False,
            support_multi_env=True,
        )
        self.policy_delay = policy_delay
        self.target_policy_noise = target_policy_noise
        self.target_noise_clip = target_noise_clip
        self.max_grad_norm = max_grad_norm
        self.reuse_critic_memory = reuse_critic_memory
        if not (actor_regularization >= 0.0):
            raise ValueError(f"actor_regularization={actor_regularization!r} must be >= 0")
        self.actor_regularization = actor_regularization
        self.sequence_length = sequence_length
        self.burn_in = burn_in
        if not (reward_scale > 0.0):
            raise ValueError(f"reward_scale={reward_scale!r} must be > 0")
        self.reward_scale = float(reward_scale)
        if gradient_steps_per_episode is not None and not (gradient_steps_per_episode > 0.0):
            raise ValueError(f"gradient_steps_per_episode={gradient_steps_per_episode!r} must be None or > 0")
        self.gradient_steps_per_episode = gradient_steps_per_episode
        if autocast_dtype not in AUTOCAST_DTYPES:
            raise ValueError(f"autocast_dtype={autocast_dtype!r} must be one of {list(AUTOCAST_DTYPES)}")
        self.autocast_dtype = autocast_dtype
        if not isinstance(autocast_heads, bool):
            raise ValueError(f"autocast_heads={autocast_heads!r} must be True or False")
        if autocast_heads and autocast_dtype is None:
            raise ValueError("autocast_heads=True needs an autocast_dtype ('bfloat16' or 'float16'); got None "
                             "(to switch mixed precision off in a config such as rtd3.yml, set autocast_heads "
                             "false too)")
        self.autocast_heads = autocast_heads
        if not (0.0 <= demonstration_fraction <= 1.0):
            raise ValueError(f"demonstration_fraction={demonstration_fraction!r} must be in [0, 1]")
        if not (bc_weight >= 0.0):
            raise ValueError(f"bc_weight={bc_weight!r} must be >= 0")
        if int(demonstration_buffer_size) != demonstration_buffer_size or demonstration_buffer_size < 1:
            raise ValueError(f"demonstration_buffer_size={demonstration_buffer_size!r} must be an integer >= 1")
        self.demonstration_fraction = float(demonstration_fraction)
        self.bc_weight = float(bc_weight)
        self.demonstration_buffer_size = int(demonstration_buffer_size)
        if not (isinstance(actor_lr_scale, numbers.Real) and 0.0 < actor_lr_scale <= 10.0):
            raise ValueError(f"actor_lr_scale={actor_lr_scale!r} must be a number in (0, 10]")
        if not (isinstance(critic_warmup_steps, numbers.Real) and math.isfinite(critic_warmup_steps)
                and int(critic_warmup_steps) == critic_warmup_steps and critic_warmup_steps >= 0):
            raise ValueError(f"critic_warmup_steps={critic_warmup_steps!r} must be an integer >= 0")
        self.actor_lr_scale = float(actor_lr_scale)
        self.critic_warmup_steps = int(critic_warmup_steps)
        if isinstance(anchor_weight, bool) or not (isinstance(anchor_weight, numbers.Real) and anchor_weight >= 0.0
                                                   and math.isfinite(anchor_weight)):
            raise ValueError(f"anchor_weight={anchor_weight!r} must be a finite number >= 0")
        if isinstance(anchor_decay_steps, bool) or not (isinstance(anchor_decay_steps, numbers.Integral)
                                                        and anchor_decay_steps >= 0):
            raise ValueError(f"anchor_decay_steps={anchor_decay_steps!r} must be an integer >= 0")
        self.anchor_weight = float(anchor_weight)
        self.anchor_decay_steps = int(anchor_decay_steps)
        if anchor_to not in ANCHOR_TARGETS:
            raise ValueError(f"anchor_to={anchor_to!r} must be one of {', '.join(ANCHOR_TARGETS)}")
        self.anchor_to = anchor_to
        # The frozen anchor actor (set_anchor_policy): its weights travel with the model, the module is rebuilt.
        self._anchor_weights: dict[str, th.Tensor] | None = None
        self._anchor_actor: th.nn.Module | None = None
        if isinstance(n_step, bool) or not isinstance(n_step, numbers.Integral) or not 1 <= n_step <= 1000:
            raise ValueError(f"n_step={n_step!r} must be an integer in [1, 1000]")
        self.n_step = int(n_step)
        if isinstance(monte_carlo_weight, bool) or not (isinstance(monte_carlo_weight, numbers.Real)
                                                        and 0.0 <= monte_carlo_weight <= 1.0):
            raise ValueError(f"monte_carlo_weight={monte_carlo_weight!r} must be a number in [0, 1]")
        self.monte_carlo_weight = float(monte_carlo_weight)
        # Privileged state of each training env's current observation (asymmetric critic), (n_envs, K).
        self._last_states: np.ndarray | None = None
        # Expert episodes (add_demonstrations); training data like the replay buffer, so not saved with the model.
        self.demonstration_buffer: EpisodicReplayBuffer | None = None
        # Episodes counted at the last train() call and the fraction of a gradient step carried over.
        self._episodes_at_last_train: int | None = None
        self._gradient_step_debt = 0.0
        # Online actor memory of each training env, advanced with the executed actions.
        self._last_rnn_states: TorchRNNStates | None = None
        # During a warm-up (num_timesteps < learning_starts) act with the policy and its noise, not at random: set
        # by a curriculum stage that continues a trained policy (CurriculumOptions.stage_warmup "policy").
        self.warmup_acts_with_policy = False
        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        if not isinstance(self.action_space, spaces.Box):
            raise ValueError(f"{type(self).__name__} needs a Box (continuous) action space, not {self.action_space}")
        if not issubclass(self.policy_class, RecurrentTD3Policy):
            raise ValueError(f"{type(self).__name__} needs a RecurrentTD3Policy (e.g. 'MlpLstmPolicy'), "
                             f"not {self.policy_class.__name__}")  # fmt: skip
        if self.replay_buffer_class is None or not issubclass(self.replay_buffer_class, EpisodicReplayBuffer):
            raise ValueError(f"{type(self).__name__} needs an EpisodicReplayBuffer replay buffer class")
        if self.sequence_length is not None or self.burn_in:
            self.replay_buffer_kwargs = {"sequence_length": self.sequence_length, "burn_in": self.burn_in,
                                         **self.replay_buffer_kwargs}
        if self.privileged_state_dim:
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "privileged_state_dim": self.privileged_state_dim}
        if self.monte_carlo_weight > 0:
            self.replay_buffer_kwargs = {**self.replay_buffer_kwargs, "return_discount": self.gamma}
        if self.autocast_dtype == "float16" and th.device(self.device).type != "cuda":
            raise ValueError(f"autocast_dtype='float16' needs a CUDA device (device={self.device}); "
                             "use 'bfloat16' on CPU")
        if self.autocast_dtype == "bfloat16" and not native_bfloat16(self.device):
            warnings.warn(f"autocast_dtype='bfloat16' on {self.device}, which has no native bf16 (a CPU without "
                          "AMX or AVX-512-BF16, or a GPU without bf16): torch emulates it and updates run several "
                          "times slower than fp32; use autocast_dtype='auto' or None", UserWarning, stacklevel=2)
        super()._setup_model()
        # fp16 gradients underflow without loss scaling; bf16 has fp32's range and needs none.
        self._grad_scaler = th.amp.GradScaler("cuda") if self.autocast_dtype == "float16" else None
        assert isinstance(self.train_freq, TrainFreq)
        if self.n_envs > 1 and self.train_freq.unit == TrainFrequencyUnit.EPISODE:
            raise ValueError(
                "SB3 only supports step-based train_freq with several envs: pass e.g. "
                "train_freq=(200, 'step') and a matching gradient_steps"
            )

    @property
    def privileged_state_dim(self) -> int:
        """Size of the privileged state the critics read (``policy_kwargs["privileged_state_dim"]``), 0 without."""
        return int((self.policy_kwargs or {}).get("privileged_state_dim", 0))

    def _reset_states(self) -> np.ndarray:
        """Privileged states of the envs' first observations (their reset infos), (n_envs, K)."""
        assert self.env is not None
        return privileged_states(self.env.unwrapped.reset_infos)

    # --- collection ----------------------------------------------------------------------------

    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ) -> tuple[int, BaseCallback]:
        if getattr(self, "anchor_weight", 0.0) > 0 and self._anchors_to_teacher:
            action_dim = int(np.prod(self.action_space.shape))
            if self.privileged_state_dim < action_dim:
                raise ValueError(f"anchor_to='teacher' reads the teacher's action ({action_dim} values) from the end "
                                 f"of the privileged state, but privileged_state_dim={self.privileged_state_dim}: "
                                 "build the env with a teacher and count its action in privileged_state_dim")
        elif getattr(self, "anchor_weight", 0.0) > 0 and getattr(self, "_anchor_weights", None) is None:
            raise ValueError(f"anchor_weight={self.anchor_weight} needs an anchor policy: call set_anchor_policy() "
                             "after loading the actor to keep near (sb3_plume train does so with --init-from)")
        env_is_reset = reset_num_timesteps or self._last_obs is None
        if env_is_reset and self.replay_buffer is not None:
            # A reset env starts new episodes: close the running ones so they are not glued together.
            self.replay_buffer.truncate_last_trajectory()
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if env_is_reset or self._last_rnn_states is None:
            assert self.env is not None
            self._last_rnn_states = self.policy.initial_state(self.env.num_envs)
        if self.privileged_state_dim and (env_is_reset or getattr(self, "_last_states", None) is None):
            self._last_states = self._reset_states()
        return result

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        """
        Act with the memory carried across steps, and advance it with the executed action.

        SB3's version calls ``predict`` without state; here the state is reset where an episode
        starts, the (noisy or warm-up random) action that the buffer stores is also the one the
        memory consumes, so the acting history equals the replayed history.
        """
        assert self._last_obs is not None and self._last_rnn_states is not None
        obs_tensor, _ = self.policy.obs_to_tensor(self._last_obs)
        assert isinstance(obs_tensor, th.Tensor)
        obs = self.policy.flatten_obs(obs_tensor)
        self.policy.set_training_mode(False)
        with th.no_grad():
            episode_starts = th.as_tensor(self._last_episode_starts, device=self.device)
            states = self.policy.reset_states(self._last_rnn_states, episode_starts)
            if self.num_timesteps < learning_starts and not getattr(self, "warmup_acts_with_policy", False):
                scaled_action = self.policy.scale_action(np.array([self.action_space.sample() for _ in range(n_envs)]))
            else:
                scaled_action = self.policy.act(obs, states).cpu().numpy()
            if action_noise is not None:
                scaled_action = np.clip(scaled_action + action_noise(), -1, 1)
            scaled_action = scaled_action.reshape(n_envs, -1).astype(np.float32)
            self._last_rnn_states = self.policy.advance(obs, th.as_tensor(scaled_action, device=self.device), states)
        buffer_action = scaled_action.reshape((n_envs, *self.action_space.shape))
        return self.policy.unscale_action(buffer_action), buffer_action

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        if self.privileged_state_dim:
            assert isinstance(replay_buffer, EpisodicReplayBuffer) and self._last_states is not None
            replay_buffer.set_current_states(self._last_states)
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        # The off-policy loop does not maintain episode starts; the next action resets memory here.
        self._last_episode_starts = dones
        if self.privileged_state_dim:
            # The state after the step (what the buffer just stored), or the next episode's first where the env
            # reset itself.
            following = replay_buffer.next_states[(replay_buffer.pos - 1) % replay_buffer.buffer_size].copy()
            if np.any(dones):
                following = np.where(np.asarray(dones)[:, None], self._reset_states(), following)
            self._last_states = following

    # --- training ------------------------------------------------------------------------------

    def set_anchor_policy(self) -> None:
        """Freeze a copy of the current actor as the anchor that ``anchor_weight`` pulls the actor towards."""
        self._anchor_weights = {k: v.detach().cpu().clone() for k, v in self.actor.state_dict().items()}
        self._anchor_actor = None

    def _anchor(self) -> th.nn.Module:
        """The anchor actor, rebuilt from its weights after a load."""
        if self._anchor_actor is None:
            assert self._anchor_weights is not None
            anchor = copy.deepcopy(self.actor)
            anchor.load_state_dict(self._anchor_weights)
            anchor.requires_grad_(False)
            anchor.eval()
            self._anchor_actor = anchor
        return self._anchor_actor

    @property
    def _anchors_to_teacher(self) -> bool:
        return getattr(self, "anchor_to", "policy") == "teacher"

    def current_anchor_weight(self) -> float:
        """``anchor_weight`` after its linear decay over the actor updates past the critic warm-up."""
        if self.anchor_weight == 0.0 or self.anchor_decay_steps == 0:
            return self.anchor_weight
        actor_updates = max(0, self._n_updates - self.critic_warmup_steps) // max(1, self.policy_delay)
        return self.anchor_weight * max(0.0, 1.0 - actor_updates / self.anchor_decay_steps)

    def _update_learning_rate(self, optimizers: list[th.optim.Optimizer] | th.optim.Optimizer) -> None:
        # SB3's version gives every optimizer the same lr; keep the actor's own scale.
        learning_rate = self.lr_schedule(self._current_progress_remaining)
        self.logger.record("train/learning_rate", learning_rate)
        for optimizer in optimizers if isinstance(optimizers, list) else [optimizers]:
            scale = self.actor_lr_scale if optimizer is self.actor.optimizer else 1.0
            for group in optimizer.param_groups:
                group["lr"] = learning_rate * scale

    @staticmethod
    def _time_major(data: EpisodicReplayBufferSamples) -> EpisodicReplayBufferSamples:
        """(N, L, ·) → (L, N, ·), the layout of the networks' RNNs (one cheap copy of the small inputs)."""
        return EpisodicReplayBufferSamples(*(None if tensor is None else tensor.transpose(0, 1).contiguous()
                                             for tensor in data))

    def _rnn_precision(self) -> contextlib.AbstractContextManager:
        """Autocast for the recurrent passes (``autocast_dtype``), or nothing; their outputs come back fp32, or stay
        in the autocast dtype for bf16 heads (``_fp32_memory``)."""
        # "auto" is resolved on the machine that runs the update, so a loaded model decides afresh.
        dtype = AUTOCAST_DTYPES[resolve_autocast_dtype(self.autocast_dtype, self.device)]
        if dtype is None:
            return contextlib.nullcontext()
        return th.autocast(device_type=th.device(self.device).type, dtype=dtype)

    def _head_precision(self) -> contextlib.AbstractContextManager:
        """Autocast for the MLP heads when ``autocast_heads`` is on; callers cast the outputs back to fp32."""
        return self._rnn_precision() if getattr(self, "autocast_heads", False) else contextlib.nullcontext()

    @property
    def _fp32_memory(self) -> bool:
        """Whether the recurrent passes return fp32: only for fp32 heads (bf16 heads would cast it back)."""
        return not getattr(self, "autocast_heads", False)

    @staticmethod
    def _critic_input(observations: th.Tensor, states: th.Tensor) -> th.Tensor:
        """What the critics' branch 1 reads besides the action: o_t, and the privileged state s_t if any."""
        return observations if states.shape[-1] == 0 else th.cat([observations, states], dim=-1)

    def _critic_targets(self, data: EpisodicReplayBufferSamples) -> th.Tensor:
        """y_t = s r_t + γ (1 − d_t) min_j Q'_j(o_{t+1}, h_{t+1}, ã), ã = μ'(o_{t+1}, h_{t+1}) + clipped noise
        (``n_step`` > 1: see :meth:`_n_step_targets`), mixed with the Monte-Carlo return (``monte_carlo_weight``)."""
        targets = self._td_targets(data)
        weight = getattr(self, "monte_carlo_weight", 0.0)
        if weight == 0:
            return targets
        if data.returns is None or data.return_known is None:
            raise ValueError("monte_carlo_weight > 0 needs a replay buffer that stores returns (return_discount)")
        mixed = (1 - weight) * targets + weight * self.reward_scale * data.returns
        return th.where(data.return_known > 0, mixed, targets)

    def _td_targets(self, data: EpisodicReplayBufferSamples) -> th.Tensor:
        """The bootstrapped targets: one-step TD, or ``n_step``'s."""
        fp32 = self._fp32_memory
        with th.no_grad():
            # One pass per target memory: index t + 1 of the sequence is h_{t+1} (it includes step t).
            with self._rnn_precision():
                next_memory = self.actor_target.memory_sequence(data.observations, data.actions, fp32)[1:]
                critic_memories = self.critic_target.memory_sequences(data.observations, data.actions, fp32)
            with self._head_precision():
                next_actions = self.actor_target(data.next_observations, next_memory).float()
            if self.target_policy_noise > 0:
                noise = th.randn_like(next_actions) * self.target_policy_noise
                next_actions = next_actions + noise.clamp(-self.target_noise_clip, self.target_noise_clip)
            next_actions = next_actions.clamp(-1, 1)
            next_input = self._critic_input(data.next_observations, data.next_states)
            with self._head_precision():
                next_q = [q.float() for q in self.critic_target(next_input, next_actions,
                                                                [m[1:] for m in critic_memories])]
            next_q_min = th.stack(next_q).min(dim=0).values
            if getattr(self, "n_step", 1) > 1:
                return self._n_step_targets(data, next_q_min)
            return self.reward_scale * data.rewards + (1 - data.dones) * self.gamma * next_q_min

    def _n_step_targets(self, data: EpisodicReplayBufferSamples, next_q_min: th.Tensor) -> th.Tensor:
        """n-step targets from the one-step bootstrap values ``next_q_min[j]`` = min_j Q'(o_{j+1}, h_{j+1}), (L, N).

        A sequence's steps run from 0 to its last valid step (the last loss step: padding and nothing else
        follows it); a done can only fall on that step, an episode's end. Step t sums m_t = min(n, valid - t)
        rewards and bootstraps from ``next_q_min[t + m_t - 1]`` unless that step is terminal.
        """
        length = data.rewards.shape[0]
        steps = th.arange(length, device=data.rewards.device)[:, None]  # (L, 1)
        # Valid length of each sequence: one past its last loss step.
        valid = ((data.mask > 0) * (steps + 1)).amax(dim=0, keepdim=True)  # (1, N)
        horizon = (valid - steps).clamp(min=1, max=self.n_step)  # m_t, (L, N)
        returns = th.zeros_like(data.rewards)
        for k in range(self.n_step):
            index = (steps + k).clamp(max=length - 1).expand_as(data.rewards)
            inside = (k < horizon).float()
            returns = returns + inside * self.gamma**k * th.gather(data.rewards, 0, index)
        last = (steps + horizon - 1).clamp(max=length - 1)
        bootstrap = (1 - th.gather(data.dones, 0, last)) * th.gather(next_q_min, 0, last)
        return self.reward_scale * returns + self.gamma**horizon.float() * bootstrap

    def _step(self, optimizer: th.optim.Optimizer, module: th.nn.Module, loss: th.Tensor) -> float:
        """One optimizer step with gradient-norm clipping; returns the gradient norm before clipping."""
        optimizer.zero_grad()
        max_norm = float("inf") if self.max_grad_norm is None else self.max_grad_norm
        if self._grad_scaler is None:
            loss.backward()
            grad_norm = th.nn.utils.clip_grad_norm_(module.parameters(), max_norm)
            optimizer.step()
        else:
            self._grad_scaler.scale(loss).backward()
            self._grad_scaler.unscale_(optimizer)
            grad_norm = th.nn.utils.clip_grad_norm_(module.parameters(), max_norm)
            self._grad_scaler.step(optimizer)  # skipped when the scaled gradients overflowed
        return float(grad_norm)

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
            # Several envs with step-based train_freq: no episode may have finished yet.
            return
        gradient_steps = self._n_gradient_steps(gradient_steps)
        if gradient_steps == 0:
            return
        self._run_updates(gradient_steps, lambda: self._sample_batch(batch_size))

    def pretrain_on_demonstrations(self, gradient_steps: int, batch_size: int | None = None) -> None:
        """
        Update actor and critics on demonstrations alone, before (or between) ``learn`` calls.

        The updates are the usual ones (critic TD targets, actor loss with the ``bc_weight`` term) on
        batches drawn only from :meth:`add_demonstrations`' buffer, so the critic learns the expert's
        values while the actor starts to imitate it (DDPGfD's pre-training; with ``bc_weight=0`` the actor
        follows the critic alone).

        :param gradient_steps: Number of updates
        :param batch_size: Sequences per update (default: the model's ``batch_size``)
        """
        if self.demonstration_buffer is None or self.demonstration_buffer.n_episodes == 0:
            raise ValueError("pretrain_on_demonstrations needs demonstrations: call add_demonstrations first")
        if int(gradient_steps) != gradient_steps or gradient_steps < 0:
            raise ValueError(f"gradient_steps={gradient_steps!r} must be an integer >= 0")
        batch_size = self.batch_size if batch_size is None else int(batch_size)
        self._setup_logger_if_needed()

        def demonstrations_only() -> tuple[EpisodicReplayBufferSamples, th.Tensor]:
            assert self.demonstration_buffer is not None
            data = self.demonstration_buffer.sample(batch_size, env=self._vec_normalize_env)
            return data, th.ones(batch_size, device=self.device)

        self._run_updates(int(gradient_steps), demonstrations_only)

    def _setup_logger_if_needed(self) -> None:
        # Before the first learn() the model has no logger yet. A silent one, set without marking it
        # custom, so learn() still builds its own (TensorBoard included) as usual.
        if not hasattr(self, "_logger"):
            from stable_baselines3.common.logger import configure

            self._logger = configure(None, [""])

    def add_demonstrations(self, demonstrations: Iterable[Demonstration]) -> int:
        """
        Store expert episodes for ``demonstration_fraction`` and ``bc_weight`` (and
        :meth:`pretrain_on_demonstrations`), in a buffer of their own beside the replay buffer.

        They are replayed exactly as collected episodes are (windows, burn-in, mirroring), from their
        first stored step with a zero memory. Not saved with the model: add them again after ``load``.

        :param demonstrations: :class:`~sb3_plume.recurrent_td3.type_aliases.Demonstration` episodes, with
            actions in the env's units (they are scaled to [-1, 1] as the replay buffer stores them)
        :return: Number of transitions stored
        """
        if self.privileged_state_dim:
            raise ValueError("demonstrations carry no privileged state: an asymmetric critic "
                             "(privileged_state_dim > 0) cannot train on them")
        if self.demonstration_buffer is None:
            # The replay buffer's settings (windows, burn-in, mirroring, timeouts), so both replay alike.
            self.demonstration_buffer = EpisodicReplayBuffer(
                self.demonstration_buffer_size, self.observation_space, self.action_space, device=self.device,
                n_envs=1, **self.replay_buffer_kwargs)
        assert isinstance(self.action_space, spaces.Box)
        obs_shape, action_shape = self.observation_space.shape, self.action_space.shape
        low, high = self.action_space.low, self.action_space.high
        stored = 0
        for k, demo in enumerate(demonstrations):
            observations = np.asarray(demo.observations, dtype=np.float32)
            actions = np.asarray(demo.actions, dtype=np.float32).reshape(-1, *action_shape)
            rewards = np.asarray(demo.rewards, dtype=np.float32).reshape(-1)
            steps = len(actions)
            if steps < 1 or observations.shape != (steps + 1, *obs_shape) or rewards.shape != (steps,):
                raise ValueError(
                    f"demonstration {k}: needs T >= 1 actions {action_shape}, T + 1 observations {obs_shape} and T "
                    f"rewards; got {actions.shape[0]} actions, observations {observations.shape}, rewards "
                    f"{rewards.shape}")
            if not (np.all(np.isfinite(observations)) and np.all(np.isfinite(rewards))):
                raise ValueError(f"demonstration {k}: observations and rewards must be finite")
            if not np.all((actions >= low) & (actions <= high)):
                raise ValueError(f"demonstration {k}: actions must lie in the action space [{low}, {high}], got "
                                 f"[{actions.min()}, {actions.max()}]")
            if steps > self.demonstration_buffer.buffer_size:
                raise ValueError(f"demonstration {k} has {steps} steps, more than demonstration_buffer_size="
                                 f"{self.demonstration_buffer_size}")
            scaled = self.policy.scale_action(actions)
            for t in range(steps):
                last = t == steps - 1
                done = last and (demo.terminated or demo.truncated)
                self.demonstration_buffer.add(
                    observations[t][None], observations[t + 1][None], scaled[t][None], rewards[t:t + 1],
                    np.array([done]), [{"TimeLimit.truncated": bool(last and demo.truncated and not demo.terminated)}])
            if not (demo.terminated or demo.truncated):
                self.demonstration_buffer.truncate_last_trajectory()
            stored += steps
        return stored

    def _sample_batch(self, batch_size: int) -> tuple[EpisodicReplayBufferSamples, th.Tensor | None]:
        """A batch from the replay buffer, with its ``demonstration_fraction`` share from the demonstrations.

        :return: the batch and a (N,) 0/1 tensor marking demonstration sequences (None: no demonstrations)
        """
        demo_buffer = self.demonstration_buffer
        n_demo = 0
        if demo_buffer is not None and demo_buffer.n_episodes > 0:
            n_demo = int(round(batch_size * self.demonstration_fraction))
        if n_demo == 0:
            return self.replay_buffer.sample(batch_size, env=self._vec_normalize_env), None
        assert demo_buffer is not None
        demo = demo_buffer.sample(n_demo, env=self._vec_normalize_env)
        is_demo = th.ones(batch_size, device=self.device)
        if n_demo == batch_size:
            return demo, is_demo
        is_demo[: batch_size - n_demo] = 0
        online = self.replay_buffer.sample(batch_size - n_demo, env=self._vec_normalize_env)
        return concat_samples(online, demo), is_demo

    def _run_updates(self, gradient_steps: int, sample) -> None:
        """``gradient_steps`` TD3 updates on batches from ``sample()`` -> (batch, demonstration marks or None)."""
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])

        actor_losses, critic_losses, critic_norms, actor_norms, pre_action_sizes = [], [], [], [], []
        bc_losses: list[float] = []
        anchor_losses: list[float] = []
        fp32 = self._fp32_memory
        for _ in range(gradient_steps):
            self._n_updates += 1
            batch, is_demo = sample()
            data = self._time_major(batch)
            # Losses are averaged over loss steps only; padding and burn-in contribute nothing.
            n_real_steps = data.mask.sum()
            target_q = self._critic_targets(data)

            # Q_j(o_t, h_t, a_t): index t of each memory sequence summarises steps < t.
            with self._rnn_precision():
                memories = [m[:-1] for m in self.critic.memory_sequences(data.observations, data.actions, fp32)]
            critic_input = self._critic_input(data.observations, data.states)
            with self._head_precision():
                current_q = [q.float() for q in self.critic(critic_input, data.actions, memories)]
            critic_loss = sum(((q - target_q) ** 2 * data.mask).sum() for q in current_q) / n_real_steps
            assert isinstance(critic_loss, th.Tensor)
            critic_losses.append(critic_loss.item())
            critic_norms.append(self._step(self.critic.optimizer, self.critic, critic_loss))

            actor_turn = self._n_updates % self.policy_delay == 0
            # During the critic warm-up the actor and its target stay as they are; the critic target follows.
            if actor_turn and self._n_updates > self.critic_warmup_steps:
                with self._rnn_precision():
                    actor_memory = self.actor.memory_sequence(data.observations, data.actions, fp32)[:-1]
                with self._head_precision():
                    pre_actions = self.actor.pre_activation(data.observations, actor_memory).float()
                actions = th.tanh(pre_actions)
                # The critic memory reads replayed (o, a) only, never the actor's output, so it enters
                # the actor loss detached: the actor loss cannot train the critic's RNN.
                if self.reuse_critic_memory:
                    # From the pass before this critic step: saves one RNN pass per update.
                    q1_memory = memories[0].detach()
                else:
                    with th.no_grad(), self._rnn_precision():
                        q1_memory = self.critic.first_memory_sequence(data.observations, data.actions, fp32)[:-1]
                # Frozen critic: gradients reach the actions only, none is computed for critic weights.
                self.critic.requires_grad_(False)
                with self._head_precision():
                    q1 = self.critic.q1_forward(critic_input, actions, q1_memory).float()
                self.critic.requires_grad_(True)
                actor_loss = -(q1 * data.mask).sum() / n_real_steps
                cloning = self.bc_weight > 0 and is_demo is not None
                anchored = self._anchor_weights is not None or self._anchors_to_teacher
                anchor_weight = self.current_anchor_weight() if anchored else 0.0
                if cloning or anchor_weight > 0:
                    # TD3+BC: the Q term in units of the batch's mean |Q|, so the weights mean the same at any
                    # reward scale.
                    q_scale = ((q1.abs() * data.mask).sum() / n_real_steps).detach().clamp(min=1e-6)
                    actor_loss = actor_loss / q_scale
                if cloning:
                    # The cloning term only on the expert's loss steps.
                    demo_mask = data.mask * is_demo[None, :]
                    squared_error = ((actions - data.actions) ** 2).sum(dim=-1)
                    bc_loss = (squared_error * demo_mask).sum() / demo_mask.sum().clamp(min=1)
                    actor_loss = actor_loss + self.bc_weight * bc_loss
                    bc_losses.append(bc_loss.item())
                if anchor_weight > 0 and self._anchors_to_teacher:
                    # The teacher's env action at each replayed step, stored by the env with the privileged
                    # state, mapped to the actor's [-1, 1] as the buffer's actions are.
                    low, high = (th.as_tensor(b, device=self.device, dtype=th.float32).reshape(-1)
                                 for b in (self.action_space.low, self.action_space.high))
                    anchor_actions = 2.0 * (data.states[..., -actions.shape[-1]:] - low) / (high - low) - 1.0
                elif anchor_weight > 0:
                    # The anchor's own memory of the replayed history, and its action at every loss step.
                    anchor = self._anchor()
                    with th.no_grad():
                        with self._rnn_precision():
                            anchor_memory = anchor.memory_sequence(data.observations, data.actions, fp32)[:-1]
                        with self._head_precision():
                            anchor_actions = anchor(data.observations, anchor_memory).float()
                if anchor_weight > 0:
                    anchor_loss = (((actions - anchor_actions) ** 2).sum(dim=-1) * data.mask).sum() / n_real_steps
                    actor_loss = actor_loss + anchor_weight * anchor_loss
                    anchor_losses.append(anchor_loss.item())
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
            if self._grad_scaler is not None:
                self._grad_scaler.update()

        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        if critic_losses:
            self.logger.record("train/critic_loss", np.mean(critic_losses))
            self.logger.record("train/critic_grad_norm", np.mean(critic_norms))
        if actor_losses:
            self.logger.record("train/actor_loss", np.mean(actor_losses))
            self.logger.record("train/actor_grad_norm", np.mean(actor_norms))
            self.logger.record("train/actor_pre_tanh_abs", np.mean(pre_action_sizes))
        if bc_losses:
            self.logger.record("train/bc_loss", np.mean(bc_losses))
        if anchor_losses:
            self.logger.record("train/anchor_loss", np.mean(anchor_losses))
            self.logger.record("train/anchor_weight", self.current_anchor_weight())

    # --- saving --------------------------------------------------------------------------------

    def set_parameters(self, load_path_or_dict, exact_match: bool = True, device: th.device | str = "auto") -> None:
        """SB3's ``set_parameters``; optimizer states laid out otherwise (saved by a version whose optimizers had
        another number of parameter groups: the RNN learning rate apart from the heads') are dropped with a
        warning, the networks loaded and the optimizers started fresh, so that ``load`` and ``--init-from`` read
        such models."""
        # Read a zip once here (as SB3's own set_parameters would), so that the fallback needs no second read.
        params = (load_path_or_dict if isinstance(load_path_or_dict, dict)
                  else load_from_zip_file(load_path_or_dict, device=device)[1])
        try:
            super().set_parameters(params, exact_match=exact_match, device=device)
        except ValueError as exc:
            if "parameter groups" not in str(exc):
                raise
            self.policy.load_state_dict(params["policy"], strict=exact_match)
            for module in (self.policy.actor, self.policy.critic):
                module.optimizer = self.policy._make_optimizer(module, self.lr_schedule(1))
            warnings.warn(f"the saved optimizer states do not fit this version's optimizers ({exc}): the networks "
                          "are loaded, the optimizers start fresh", UserWarning, stacklevel=2)

    def load_replay_buffer(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        truncate_last_traj: bool = True,
    ) -> None:
        """
        Load a replay buffer from a pickle file (only from a trusted source: pickles run code).

        :param path: Path to the pickled replay buffer
        :param truncate_last_traj: Close the episodes that were running when the buffer was saved
            (``False`` only if the env continues those very episodes)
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
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        # The live memory belongs to the running episodes, not to the model (as in sb3-contrib).
        # Demonstrations are training data, like the replay buffer (SB3 excludes that too).
        return [*super()._excluded_save_params(), "_last_rnn_states", "_grad_scaler", "demonstration_buffer",
                "_last_states", "_anchor_actor"]
