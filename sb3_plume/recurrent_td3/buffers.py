"""Replay buffer of whole episodes for recurrent off-policy learning."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.vec_env import VecNormalize

from sb3_plume.recurrent_td3.type_aliases import EpisodicReplayBufferSamples


def privileged_states(infos: list[dict[str, Any]]) -> np.ndarray:
    """``info["privileged_state"]`` of each env, stacked (n_envs, K); ``ValueError`` if an env gives none."""
    try:
        return np.stack([np.asarray(info["privileged_state"], dtype=np.float32) for info in infos])
    except KeyError:
        raise ValueError("privileged_state_dim > 0 needs the env to put its privileged state in "
                         "info['privileged_state'], at reset and at every step") from None


class EpisodicReplayBuffer(ReplayBuffer):
    """
    Replay buffer that samples whole episodes (or training windows of them), zero-padded and masked, for
    recurrent critics and actors.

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
    :param sequence_length: ``None`` samples whole episodes, uniformly over episodes. An integer W
        samples training windows of at most W loss steps instead, so that every stored transition is
        equally likely to be trained on (as a transition buffer samples): an episode of length l is
        drawn with probability proportional to l + W - 1 and the window's first loss step uniformly
        from -(W - 1) to l - 1, clipped to the episode. Windows are cheaper than whole padded episodes
        and a batch of them holds more independent samples.
    :param burn_in: With ``sequence_length``: up to this many steps before each window are replayed
        (from the episode's zero memory when the window starts within ``burn_in`` steps of it) to warm
        the memory up; they are masked out of the losses (R2D2's burn-in, from a zero state)
    :param privileged_state_dim: K > 0 also stores a privileged state per step, for an asymmetric critic: the
        state that goes with each observation (set by the algorithm with :meth:`set_current_states` before each
        ``add``) and the one after the step (``info["privileged_state"]`` of the step's info). 0: none
    :param return_discount: A discount gamma in [0, 1]: when an episode closes, store each of its steps'
        Monte-Carlo return sum_k gamma^k r_{t+k} up to the episode's end (sampled as ``returns``, known only for
        episodes that ended in a terminal state, ``return_known``), for critic targets that mix in whole-episode
        returns. ``None`` (default): none stored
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
        sequence_length: int | None = None,
        burn_in: int = 0,
        privileged_state_dim: int = 0,
        return_discount: float | None = None,
    ):
        if return_discount is not None and not (isinstance(return_discount, (int, float))
                                                and 0.0 <= return_discount <= 1.0):
            raise ValueError(f"return_discount={return_discount!r} must be None or a discount in [0, 1]")
        if sequence_length is not None and (int(sequence_length) != sequence_length or sequence_length < 1):
            raise ValueError(f"sequence_length={sequence_length!r} must be None (whole episodes) or an integer >= 1")
        if int(burn_in) != burn_in or burn_in < 0:
            raise ValueError(f"burn_in={burn_in!r} must be an integer >= 0")
        if burn_in > 0 and sequence_length is None:
            raise ValueError(f"burn_in={burn_in!r} needs a sequence_length (whole episodes start from a zero state)")
        self.sequence_length = None if sequence_length is None else int(sequence_length)
        self.burn_in = int(burn_in)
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
        if int(privileged_state_dim) != privileged_state_dim or privileged_state_dim < 0:
            raise ValueError(f"privileged_state_dim={privileged_state_dim!r} must be an integer >= 0")
        self.privileged_state_dim = int(privileged_state_dim)
        shape = (self.buffer_size, self.n_envs, self.privileged_state_dim)
        self.states = np.zeros(shape, dtype=np.float32)
        self.next_states = np.zeros(shape, dtype=np.float32)
        self._current_states: np.ndarray | None = None
        self.return_discount = None if return_discount is None else float(return_discount)
        if self.return_discount is not None:
            self.returns = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)
            self.return_known = np.zeros((self.buffer_size, self.n_envs), dtype=np.float32)
        self.ep_start = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        self.ep_length = np.zeros((self.buffer_size, self.n_envs), dtype=np.int64)
        self._current_ep_start = np.zeros(self.n_envs, dtype=np.int64)
        # Steps stored so far of each env's unfinished episode.
        self._running_steps = np.zeros(self.n_envs, dtype=np.int64)
        # (start row, env) -> length of every complete episode, kept as episodes close or are overwritten,
        # so that sampling never scans the whole (often 10^6-row) storage; arrays rebuilt when it changed.
        self._complete: dict[tuple[int, int], int] = {}
        self._complete_arrays: tuple[np.ndarray, np.ndarray] | None = None

    def set_current_states(self, states: np.ndarray) -> None:
        """The privileged state of each env's current observation, (n_envs, K): stored with the next ``add``."""
        states = np.asarray(states, dtype=np.float32)
        if states.shape != (self.n_envs, self.privileged_state_dim):
            raise ValueError(f"privileged states must be shaped ({self.n_envs}, {self.privileged_state_dim}), got "
                             f"{states.shape}")
        self._current_states = states

    def _store_states(self, infos: list[dict[str, Any]]) -> None:
        """Write s_t (set before) and s_{t+1} (from ``infos``) at the row ``add`` is about to fill."""
        if self._current_states is None:
            raise ValueError(f"privileged_state_dim={self.privileged_state_dim}: call set_current_states before add")
        following = privileged_states(infos)
        if following.shape != (self.n_envs, self.privileged_state_dim):
            raise ValueError(f"info['privileged_state'] must hold {self.privileged_state_dim} values, got "
                             f"{following.shape[1:]}")
        self.states[self.pos] = self._current_states
        self.next_states[self.pos] = following
        self._current_states = None  # each add needs its own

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
                self._complete.pop((int(old_start), env_idx), None)
                self._complete_arrays = None
        if (self._running_steps >= self.buffer_size).any():
            # The running episode would overwrite its own beginning: refuse rather than corrupt it.
            raise ValueError(
                f"An episode is longer than the buffer's capacity per env ({self.buffer_size} steps): "
                "increase buffer_size"
            )
        self.ep_start[self.pos] = self._current_ep_start
        if self.privileged_state_dim:
            self._store_states(infos)
        super().add(obs, next_obs, action, reward, done, infos)
        self._running_steps += 1
        for env_idx in np.flatnonzero(done):
            self._close_episode(int(env_idx))

    def _close_episode(self, env_idx: int) -> None:
        """Record the length of env ``env_idx``'s episode, whose last step is the row before ``pos``."""
        start, length = self._current_ep_start[env_idx], self._running_steps[env_idx]
        rows = np.arange(start, start + length) % self.buffer_size
        self.ep_length[rows, env_idx] = length
        if length > 0:
            if self.return_discount is not None:
                self._store_returns(rows, env_idx)
            self._complete[(int(start), env_idx)] = int(length)
            self._complete_arrays = None
        self._current_ep_start[env_idx] = self.pos
        self._running_steps[env_idx] = 0

    def _store_returns(self, rows: np.ndarray, env_idx: int) -> None:
        """Each step's discounted return to the episode's end, summed backwards over the episode's ``rows``."""
        rewards = self.rewards[rows, env_idx].astype(np.float64)
        returns = np.empty_like(rewards)
        following = 0.0
        for t in range(len(rows) - 1, -1, -1):
            following = rewards[t] + self.return_discount * following
            returns[t] = following
        last = rows[-1]
        # A truncation (time limit with handle_timeout_termination, or truncate_last_trajectory) leaves the return
        # after the cut unknown; only an episode that reached a terminal state has its whole return.
        terminal = bool(self.dones[last, env_idx]) and not bool(self.timeouts[last, env_idx])
        self.returns[rows, env_idx] = returns
        self.return_known[rows, env_idx] = float(terminal)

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

    def discard_unfinished_episodes(self) -> None:
        """
        Forget the unfinished episodes: they are never sampled, and their rows are reused as they wrap.

        Call it instead of :meth:`truncate_last_trajectory` when the env restarts those very episodes
        from their first step (a resumed training run with several envs), so they are not stored twice.
        """
        self._current_ep_start[:] = self.pos
        self._running_steps[:] = 0

    def reset(self) -> None:
        super().reset()
        self._complete = {}
        self._complete_arrays = None
        self.ep_length[:] = 0
        self._current_ep_start[:] = 0
        self._running_steps[:] = 0

    def _episode_starts(self) -> tuple[np.ndarray, np.ndarray]:
        """(row, env) indices of the first step of every complete episode."""
        if self._complete_arrays is None:
            keys = np.array(sorted(self._complete), dtype=np.int64).reshape(-1, 2)
            self._complete_arrays = (keys[:, 0], keys[:, 1])
        return self._complete_arrays

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> EpisodicReplayBufferSamples:  # type: ignore[override]
        """
        Sample ``batch_size`` complete episodes, or training windows of them (``sequence_length``).

        Draws use NumPy's global generator, as SB3's buffers do, so the algorithm's seed makes
        sampling reproducible. Episodes are drawn with replacement, as SB3 samples transitions.

        :param batch_size: Number of sequences N
        :param env: Associated VecNormalize, to normalize observations and rewards
        :return: (N, L, ·) tensors padded with zeros to the longest sampled sequence L, and the loss mask
        """
        start_rows, env_indices = self._episode_starts()
        if start_rows.size == 0:
            raise ValueError("The replay buffer holds no complete episode yet")
        if self.sequence_length is None:
            chosen = np.random.randint(0, start_rows.size, size=batch_size)  # noqa: NPY002
            lengths = self.ep_length[start_rows[chosen], env_indices[chosen]]
            return self._get_sequences(start_rows[chosen], env_indices[chosen], np.zeros_like(lengths),
                                       np.zeros_like(lengths), lengths, env)
        window = self.sequence_length
        lengths = self.ep_length[start_rows, env_indices]
        weights = (lengths + window - 1).astype(np.float64)
        chosen = np.random.choice(start_rows.size, size=batch_size, p=weights / weights.sum())  # noqa: NPY002
        lengths = lengths[chosen]
        first = np.random.randint(-(window - 1), lengths)  # noqa: NPY002
        loss_start = np.maximum(first, 0)
        loss_end = np.minimum(first + window, lengths)
        replay_start = np.maximum(loss_start - self.burn_in, 0)
        return self._get_sequences(start_rows[chosen], env_indices[chosen], replay_start, loss_start, loss_end, env)

    def _get_sequences(
        self,
        start_rows: np.ndarray,
        env_indices: np.ndarray,
        replay_start: np.ndarray,
        loss_start: np.ndarray,
        loss_end: np.ndarray,
        env: VecNormalize | None = None,
    ) -> EpisodicReplayBufferSamples:
        """Steps ``replay_start`` … ``loss_end - 1`` of the episodes at ``start_rows``, loss from ``loss_start``."""
        lengths = loss_end - replay_start
        max_length = int(lengths.max())
        offsets = np.arange(max_length)
        rows = (start_rows[:, None] + replay_start[:, None] + offsets) % self.buffer_size
        cols = env_indices[:, None]
        valid = offsets[None, :] < lengths[:, None]  # (N, L)
        mask = valid & (offsets[None, :] >= (loss_start - replay_start)[:, None])

        def padded(array: np.ndarray) -> np.ndarray:
            # Zero every step past the sequence's end (those rows hold other steps or episodes).
            return np.where(valid.reshape(valid.shape + (1,) * (array.ndim - 2)), array, 0).astype(np.float32)

        dones = self.dones[rows, cols] * (1 - self.timeouts[rows, cols])
        observations, actions = self.observations[rows, cols], self.actions[rows, cols]
        next_observations = self.next_observations[rows, cols]
        if self.privileged_state_dim:
            states, next_states = self.states[rows, cols], self.next_states[rows, cols]
        else:  # without a privileged state: empty (N, L, 0) arrays
            states = next_states = np.zeros((*rows.shape, 0), dtype=np.float32)
        returns = None
        if self.return_discount is not None:
            if env is not None and getattr(env, "norm_reward", False):
                raise ValueError("return_discount needs unnormalised rewards: the stored returns are sums of the "
                                 "raw rewards, the VecNormalize env normalises them (norm_reward=True)")
            returns = (padded(self.returns[rows, cols]), padded(self.return_known[rows, cols]))
        data = (
            padded(self._normalize_obs(observations, env)),
            padded(actions),
            padded(self._normalize_obs(next_observations, env)),
            padded(dones),
            padded(self._normalize_reward(self.rewards[rows, cols], env)),
            mask.astype(np.float32),
            padded(states),
            padded(next_states),
            *(returns or ()),
        )
        return EpisodicReplayBufferSamples(*tuple(map(self.to_torch, data)))
