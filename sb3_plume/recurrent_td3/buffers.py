"""Replay buffer of whole episodes for recurrent off-policy learning."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.vec_env import VecNormalize

from sb3_plume.recurrent_td3.type_aliases import EpisodicReplayBufferSamples


class EpisodicReplayBuffer(ReplayBuffer):
    """
    Replay buffer that samples whole episodes, zero-padded and masked, for recurrent critics and actors.

    Storage is SB3's ``ReplayBuffer`` layout, ``(buffer_size // n_envs, n_envs, ...)``: each env column
    is a ring buffer that is contiguous in time, so an episode is a run of rows in one column.
    Episode bookkeeping follows SB3's ``HerReplayBuffer``: ``ep_start[i, e]`` is the row where the
    episode holding row ``i`` of column ``e`` starts and ``ep_length[i, e]`` its length, which stays 0
    while the episode is unfinished (so it cannot be sampled) and is reset to 0 for a whole episode as
    soon as any of its rows is overwritten (so a sampled episode is always complete and never mixes
    two episodes).

    :param buffer_size: Max number of transitions in the buffer (over all envs)
    :param observation_space: Observation space
    :param action_space: Action space
    :param device: PyTorch device
    :param n_envs: Number of parallel environments
    :param optimize_memory_usage: Not supported (the last step of an episode needs its own next
        observation); must be ``False``
    :param handle_timeout_termination: Bootstrap through time-limit truncations
        (``info["TimeLimit.truncated"]``) instead of treating them as terminal
    """

    ep_start: np.ndarray
    ep_length: np.ndarray

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Space,
        action_space: spaces.Space,
        device: str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
    ):
        if optimize_memory_usage:
            raise ValueError("EpisodicReplayBuffer does not support optimize_memory_usage=True")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=False,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.ep_start = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        self.ep_length = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        self._current_ep_start = np.zeros(self.n_envs, dtype=np.int64)
        # Steps stored so far of each env's unfinished episode.
        self._running_steps = np.zeros(self.n_envs, dtype=np.int64)

    @property
    def n_episodes(self) -> int:
        """Number of complete episodes that can be sampled."""
        return int(self._episode_starts()[0].size)

    def add(
        self,
        obs: np.ndarray,
        next_obs: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        for env_idx in range(self.n_envs):
            # Writing over any row of an old episode deletes the whole episode: a partial
            # episode would replay a history that starts in the middle.
            old_length = self.ep_length[self.pos, env_idx]
            if old_length > 0:
                old_start = self.ep_start[self.pos, env_idx]
                self.ep_length[np.arange(old_start, old_start + old_length) % self.buffer_size, env_idx] = 0
        if (self._running_steps >= self.buffer_size).any():
            # The running episode would overwrite its own beginning: refuse rather than corrupt it.
            raise ValueError(
                f"An episode is longer than the buffer's capacity per env ({self.buffer_size} steps): "
                "increase buffer_size"
            )
        self.ep_start[self.pos] = self._current_ep_start
        super().add(obs, next_obs, action, reward, done, infos)
        self._running_steps += 1
        for env_idx in np.flatnonzero(done):
            self._close_episode(int(env_idx))

    def _close_episode(self, env_idx: int) -> None:
        """Record the length of env ``env_idx``'s episode, whose last step is the row before ``pos``."""
        start, length = self._current_ep_start[env_idx], self._running_steps[env_idx]
        self.ep_length[np.arange(start, start + length) % self.buffer_size, env_idx] = length
        self._current_ep_start[env_idx] = self.pos
        self._running_steps[env_idx] = 0

    def truncate_last_trajectory(self) -> None:
        """
        Close every unfinished episode so that it can be sampled, bootstrapping from its last step.

        Call it when the env is reset while episodes are running (a new ``learn()`` call, or after
        loading the buffer): otherwise the next episode would be glued to the unfinished one.
        """
        running = np.flatnonzero(self._running_steps > 0)
        if running.size == 0:
            return
        warnings.warn(
            "The last trajectory in the replay buffer will be truncated.\n"
            "If you are in the same episode as when the replay buffer was saved,\n"
            "you should use `truncate_last_traj=False` to avoid that issue.",
            stacklevel=2,
        )
        last = (self.pos - 1) % self.buffer_size
        for env_idx in running:
            self.dones[last, env_idx] = True
            if self.handle_timeout_termination:
                # Not a real timeout, but it makes the target bootstrap instead of ending the return.
                self.timeouts[last, env_idx] = True
            self._close_episode(int(env_idx))

    def reset(self) -> None:
        super().reset()
        self.ep_length[:] = 0
        self._current_ep_start[:] = 0
        self._running_steps[:] = 0

    def _episode_starts(self) -> tuple[np.ndarray, np.ndarray]:
        """(row, env) indices of the first step of every complete episode."""
        rows = np.arange(self.buffer_size)[:, None]
        return np.nonzero((self.ep_length > 0) & (self.ep_start == rows))

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> EpisodicReplayBufferSamples:  # type: ignore[override]
        """
        Sample ``batch_size`` complete episodes uniformly (with replacement, as SB3 samples transitions).

        :param batch_size: Number of episodes N
        :param env: Associated VecNormalize, to normalize observations and rewards
        :return: (N, L, ·) tensors padded with zeros to the longest sampled episode L, and the mask
        """
        start_rows, env_indices = self._episode_starts()
        if start_rows.size == 0:
            raise ValueError("The replay buffer holds no complete episode yet")
        # NumPy's global generator, as SB3's buffers use: the algorithm's seed makes sampling reproducible.
        chosen = np.random.randint(0, start_rows.size, size=batch_size)  # noqa: NPY002
        return self._get_episodes(start_rows[chosen], env_indices[chosen], env)

    def _get_episodes(
        self, start_rows: np.ndarray, env_indices: np.ndarray, env: VecNormalize | None = None
    ) -> EpisodicReplayBufferSamples:
        lengths = self.ep_length[start_rows, env_indices]
        max_length = int(lengths.max())
        offsets = np.arange(max_length)
        rows = (start_rows[:, None] + offsets) % self.buffer_size
        cols = env_indices[:, None]
        mask = offsets[None, :] < lengths[:, None]  # (N, L)

        def padded(array: np.ndarray) -> np.ndarray:
            # Zero every step past the episode's end (those rows hold other episodes).
            return np.where(mask.reshape(mask.shape + (1,) * (array.ndim - 2)), array, 0).astype(np.float32)

        dones = self.dones[rows, cols] * (1 - self.timeouts[rows, cols])
        data = (
            padded(self._normalize_obs(self.observations[rows, cols], env)),
            padded(self.actions[rows, cols]),
            padded(self._normalize_obs(self.next_observations[rows, cols], env)),
            padded(dones),
            padded(self._normalize_reward(self.rewards[rows, cols], env)),
            mask.astype(np.float32),
        )
        return EpisodicReplayBufferSamples(*tuple(map(self.to_torch, data)))
