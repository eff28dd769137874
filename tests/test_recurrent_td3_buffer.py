"""EpisodicReplayBuffer invariants: whole episodes, zero padding, masks, overwrite, several envs."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

from sb3_plume.recurrent_td3 import EpisodicReplayBuffer

OBS_SPACE = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
ACTION_SPACE = spaces.Box(-1, 1, shape=(1,), dtype=np.float32)


def make_buffer(size: int, n_envs: int = 1) -> EpisodicReplayBuffer:
    return EpisodicReplayBuffer(size, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=n_envs)


def add_episodes(buffer: EpisodicReplayBuffer, lengths_per_env: list[list[int]], truncated: bool = False) -> None:
    """Add episodes whose obs are [episode id, step]; episode ids are 1, 2, … in order, per env."""
    n_envs = buffer.n_envs
    queues = [[(ep_id, length) for ep_id, length in enumerate(lengths, start=1)] for lengths in lengths_per_env]
    t = np.zeros(n_envs, dtype=int)
    while any(queues):
        obs = np.zeros((n_envs, 2), dtype=np.float32)
        done = np.zeros(n_envs, dtype=bool)
        infos = [{} for _ in range(n_envs)]
        active = np.array([bool(q) for q in queues])
        for e, queue in enumerate(queues):
            if not queue:
                continue
            ep_id, length = queue[0]
            obs[e] = [ep_id, t[e]]
            if t[e] == length - 1:
                done[e] = True
                infos[e] = {"TimeLimit.truncated": truncated}
        if not active.all():
            raise AssertionError("helper needs equal total lengths per env")
        next_obs = obs + np.array([0, 1], dtype=np.float32)
        buffer.add(obs, next_obs, obs[:, :1] / 100, -obs[:, 1], done, infos)
        for e, queue in enumerate(queues):
            t[e] += 1
            if done[e]:
                queue.pop(0)
                t[e] = 0


def check_batch(batch, expected_lengths: dict[float, int]) -> None:
    obs, mask = batch.observations.numpy(), batch.mask.numpy()
    lengths = mask.sum(axis=1).astype(int)
    assert obs.shape[1] == lengths.max()  # L trimmed to the batch's longest episode
    for row, length in enumerate(lengths):
        ep_ids = obs[row, :length, 0]
        assert (ep_ids == ep_ids[0]).all()  # never crosses into another episode
        assert length == expected_lengths[float(ep_ids[0])]
        np.testing.assert_array_equal(obs[row, :length, 1], np.arange(length))  # in time order
        np.testing.assert_array_equal(mask[row], np.arange(obs.shape[1]) < length)
        for tensor in (batch.observations, batch.actions, batch.next_observations, batch.rewards, batch.dones):
            assert (tensor.numpy()[row, length:] == 0).all()  # padding is zero
        dones = batch.dones.numpy()[row, :length]
        np.testing.assert_array_equal(dones, np.arange(length) == length - 1)


def test_samples_whole_padded_masked_episodes():
    buffer = make_buffer(100)
    lengths = [3, 7, 1, 5]
    add_episodes(buffer, [lengths])
    assert buffer.n_episodes == 4
    batch = buffer.sample(64)
    assert batch.observations.shape[0] == 64 and batch.rewards.shape == batch.mask.shape
    check_batch(batch, {float(i): n for i, n in enumerate(lengths, start=1)})
    np.testing.assert_allclose(batch.next_observations[..., 1], (batch.observations[..., 1] + 1) * batch.mask)


def test_unfinished_episode_is_not_sampled():
    buffer = make_buffer(100)
    add_episodes(buffer, [[4]])
    buffer.add(np.ones((1, 2)), np.ones((1, 2)), np.zeros((1, 1)), np.zeros(1), np.array([False]), [{}])
    assert buffer.n_episodes == 1
    assert buffer.sample(8).observations.shape[1] == 4


def test_overwrite_invalidates_the_whole_old_episode():
    buffer = make_buffer(10)
    add_episodes(buffer, [[4, 4, 4]])  # episode 3 wraps to rows 8, 9, 0, 1: episode 1 is half overwritten
    assert buffer.n_episodes == 2
    batch = buffer.sample(200)
    assert set(np.unique(batch.observations[:, 0, 0].numpy())) == {2.0, 3.0}
    check_batch(batch, {2.0: 4, 3.0: 4})


def test_several_envs_keep_episodes_in_their_column():
    buffer = make_buffer(40, n_envs=2)
    assert buffer.observations.shape == (20, 2, 2)  # SB3's layout
    add_episodes(buffer, [[2, 6, 4], [5, 5, 2]])
    assert buffer.n_episodes == 6
    batch = buffer.sample(300)
    # Episode ids repeat across columns; lengths identify them: every row must be one whole episode.
    obs, mask = batch.observations.numpy(), batch.mask.numpy()
    for row, length in enumerate(mask.sum(axis=1).astype(int)):
        assert (obs[row, :length, 0] == obs[row, 0, 0]).all()
        np.testing.assert_array_equal(obs[row, :length, 1], np.arange(length))
        assert (obs[row, length:] == 0).all()
    assert sorted(set(mask.sum(axis=1).astype(int))) == [2, 4, 5, 6]


def test_timeouts_bootstrap_and_truncate_last_trajectory():
    buffer = make_buffer(50)
    add_episodes(buffer, [[3]], truncated=True)
    assert buffer.sample(4).dones.sum() == 0  # a time-limit truncation is not terminal
    for t in range(2):  # an unfinished episode, e.g. when the buffer was saved mid-episode
        buffer.add(np.array([[9, t]]), np.array([[9, t + 1]]), np.zeros((1, 1)), np.zeros(1), np.array([False]), [{}])
    with pytest.warns(UserWarning, match="truncated"):
        buffer.truncate_last_trajectory()
    assert buffer.n_episodes == 2
    batch = buffer.sample(50)
    assert batch.dones.sum() == 0  # closed by truncation: bootstrapped, not a failure
    assert sorted(set(batch.mask.sum(axis=1).int().tolist())) == [2, 3]


def test_episode_longer_than_buffer_is_refused():
    buffer = make_buffer(4)
    with pytest.raises(ValueError, match="longer than the buffer"):
        add_episodes(buffer, [[6]])


def test_optimize_memory_usage_is_refused():
    with pytest.raises(ValueError, match="optimize_memory_usage"):
        EpisodicReplayBuffer(10, OBS_SPACE, ACTION_SPACE, optimize_memory_usage=True, handle_timeout_termination=False)


def make_window_buffer(size: int, window: int, burn_in: int = 0) -> EpisodicReplayBuffer:
    return EpisodicReplayBuffer(size, OBS_SPACE, ACTION_SPACE, device="cpu", sequence_length=window, burn_in=burn_in)


def test_windows_stay_in_one_episode_with_burn_in_masked():
    buffer = make_window_buffer(200, window=4, burn_in=2)
    lengths = {1.0: 9, 2.0: 3, 3.0: 12}
    add_episodes(buffer, [list(lengths.values())])
    batch = buffer.sample(500)
    obs, mask = batch.observations.numpy(), batch.mask.numpy()
    valid = (obs[..., 0] > 0)  # episode ids start at 1, padding is 0
    assert obs.shape[1] <= 4 + 2
    for row in range(obs.shape[0]):
        n = int(valid[row].sum())
        ep, steps = obs[row, 0, 0], obs[row, :n, 1]
        assert (obs[row, :n, 0] == ep).all() and valid[row, :n].all()  # one episode, padding at the end only
        np.testing.assert_array_equal(steps, steps[0] + np.arange(n))  # consecutive steps in time order
        loss = mask[row].astype(bool)
        assert 1 <= loss.sum() <= 4 and not loss[n:].any()
        first_loss = int(np.argmax(loss))
        # Burn-in: at most 2 masked steps before the window, fewer only where the episode starts.
        assert first_loss == min(2, int(steps[first_loss]))
        assert loss[first_loss:n].all()
        assert steps[-1] <= lengths[float(ep)] - 1
        # A window reaching the episode's end carries its terminal flag.
        np.testing.assert_array_equal(batch.dones.numpy()[row, :n], steps == lengths[float(ep)] - 1)


def test_windows_train_every_transition_equally_often():
    """Each stored step is in a sampled window's loss equally often, whatever its episode's length."""
    buffer = make_window_buffer(400, window=5)
    lengths = [3, 20, 7, 50]
    add_episodes(buffer, [lengths])
    counts = {}
    for _ in range(40):
        batch = buffer.sample(512)
        obs, mask = batch.observations.numpy(), batch.mask.numpy().astype(bool)
        for ep, step in zip(obs[..., 0][mask], obs[..., 1][mask], strict=True):
            counts[(ep, step)] = counts.get((ep, step), 0) + 1
    assert len(counts) == sum(lengths)
    values = np.array(list(counts.values()), dtype=float)
    # Uniform coverage: the spread is sampling noise only (about 1/sqrt(mean) relative).
    assert values.std() / values.mean() < 4 / np.sqrt(values.mean())
    assert values.min() > 0.8 * values.mean() and values.max() < 1.2 * values.mean()


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(sequence_length=0), "sequence_length=0"),
    (dict(sequence_length=2.5), "sequence_length=2.5"),
    (dict(sequence_length=8, burn_in=-1), "burn_in=-1"),
    (dict(burn_in=4), "needs a sequence_length"),
])
def test_bad_window_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        EpisodicReplayBuffer(10, OBS_SPACE, ACTION_SPACE, **kwargs)


def test_discarded_unfinished_episode_is_never_sampled_and_rows_are_reused():
    buffer = make_buffer(12)
    add_episodes(buffer, [[3]])
    for t in range(4):  # an unfinished episode, restarted elsewhere
        buffer.add(np.array([[9, t]]), np.array([[9, t + 1]]), np.zeros((1, 1)), np.zeros(1), np.array([False]), [{}])
    buffer.discard_unfinished_episodes()
    add_episodes(buffer, [[5]])
    assert buffer.n_episodes == 2
    batch = buffer.sample(64)
    assert 9.0 not in set(batch.observations[:, :, 0].numpy().ravel())
    assert sorted(set(batch.mask.sum(axis=1).int().tolist())) == [3, 5]
    assert buffer.pos == 12 % buffer.buffer_size  # the new episode was written after the discarded rows


def test_episode_index_matches_a_full_scan_through_wraps_and_overwrites():
    rng = np.random.default_rng(0)
    buffer = make_buffer(60, n_envs=3)
    lengths = [list(rng.integers(1, 9, size=40)) for _ in range(3)]
    total = min(sum(ls) for ls in lengths)
    lengths = [ls[: np.searchsorted(np.cumsum(ls), total, side="right")] for ls in lengths]
    for ls in lengths:  # equal totals per env, as the helper needs
        ls.append(total - sum(ls)) if total > sum(ls) else None
    add_episodes(buffer, lengths)
    rows = np.arange(buffer.buffer_size)[:, None]
    scan = np.nonzero((buffer.ep_length > 0) & (buffer.ep_start == rows))
    fast = buffer._episode_starts()
    np.testing.assert_array_equal(np.stack(scan), np.stack(fast))
