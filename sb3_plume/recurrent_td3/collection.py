"""Collection with a memory carried across steps, for recurrent off-policy algorithms (RecurrentTD3, RDPG)."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.type_aliases import MaybeCallback

from sb3_plume.recurrent_td3.buffers import EpisodicReplayBuffer, privileged_states
from sb3_plume.recurrent_td3.recurrent_policy import RecurrentTD3Policy
from sb3_plume.recurrent_td3.type_aliases import TorchRNNStates


class RecurrentCollection(OffPolicyAlgorithm):
    """SB3's off-policy collection, with the actor's memory carried across steps and reset where an episode starts,
    and, for an asymmetric critic, the privileged state of every step stored beside it.

    The privileged state is read by its key only: ``info["privileged_state"]`` of the step infos and of the base
    VecEnv's ``reset_infos``. The executed (noisy or warm-up random) action is the one the memory consumes, so the
    acting history equals the replayed history.
    """

    policy: RecurrentTD3Policy
    _last_rnn_states: TorchRNNStates | None
    _last_states: np.ndarray | None
    warmup_acts_with_policy: bool

    @property
    def privileged_state_dim(self) -> int:
        """Size of the privileged state the critics read (``policy_kwargs["privileged_state_dim"]``), 0 without."""
        return int((self.policy_kwargs or {}).get("privileged_state_dim", 0))

    def _reset_states(self) -> np.ndarray:
        """Privileged states of the envs' first observations, from the base VecEnv's reset infos, (n_envs, K)."""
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
        env_is_reset = reset_num_timesteps or self._last_obs is None
        if env_is_reset and self.replay_buffer is not None:
            # A reset env starts new episodes: close the running ones so they are not glued together.
            self.replay_buffer.truncate_last_trajectory()
        result = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        assert self.env is not None
        if env_is_reset or self._last_rnn_states is None:
            self._last_rnn_states = self.policy.initial_state(self.env.num_envs)
        if self.privileged_state_dim and (env_is_reset or self._last_states is None):
            self._last_states = self._reset_states()
        return result

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Act with the memory carried across steps, and advance it with the executed action.

        SB3's version calls ``predict`` without state; here the state is reset where an episode starts, and the
        (noisy or warm-up random) action that the buffer stores is the one the memory consumes, so the acting
        history equals the replayed history.
        """
        assert self._last_obs is not None and self._last_rnn_states is not None
        obs_tensor, _ = self.policy.obs_to_tensor(self._last_obs)
        assert isinstance(obs_tensor, th.Tensor)
        obs = self.policy.flatten_obs(obs_tensor)
        self.policy.set_training_mode(False)
        with th.no_grad():
            episode_starts = th.as_tensor(self._last_episode_starts, device=self.device)
            states = self.policy.reset_states(self._last_rnn_states, episode_starts)
            if self.num_timesteps < learning_starts and not self.warmup_acts_with_policy:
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
            # The state after the step (the buffer just stored it from the step's info), or the next episode's
            # first where the env reset itself.
            following = replay_buffer.next_states[(replay_buffer.pos - 1) % replay_buffer.buffer_size].copy()
            if np.any(dones):
                following = np.where(np.asarray(dones)[:, None], self._reset_states(), following)
            self._last_states = following
