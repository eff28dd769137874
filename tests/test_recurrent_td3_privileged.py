"""The asymmetric (privileged) critic: stored with the replay, read by the critics only, never needed to act."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from privileged_cue_recall import PrivilegedCueRecallEnv
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_plume.recurrent_td3 import RecurrentTD3, export_policy, load_exported_policy

NOISE = NormalActionNoise(np.zeros(1), 0.3 * np.ones(1))


def cue_model(seed: int, privileged_state_dim: int = 2, n_envs: int = 1, **kwargs) -> RecurrentTD3:
    env = make_vec_env(PrivilegedCueRecallEnv, n_envs=n_envs, seed=seed)
    policy_kwargs = dict(features_dim=32, rnn_hidden_size=32, net_arch=[32], privileged_state_dim=privileged_state_dim)
    policy_kwargs.update(kwargs.pop("policy_kwargs", {}))
    return RecurrentTD3("MlpLstmPolicy", env, learning_rate=3e-3, gamma=0.5, gradient_steps=4, policy_delay=1,
                        action_noise=NOISE, learning_starts=100, policy_kwargs=policy_kwargs, seed=seed, **kwargs)


def test_the_buffer_stores_the_state_of_each_observation_and_the_one_after_it():
    model = cue_model(0, n_envs=2, train_freq=(10, "step")).learn(60)
    buffer = model.replay_buffer
    rows = buffer.pos
    # The state time advances by one step per row inside an episode, and s_{t+1} is the next row's s_t.
    times, following = buffer.states[:rows, :, 1], buffer.next_states[:rows, :, 1]
    np.testing.assert_allclose(following - times, 0.1, atol=1e-6)
    ends = buffer.dones[:rows - 1].astype(bool)
    np.testing.assert_allclose(np.where(ends, 0.0, buffer.states[1:rows, :, 1]), np.where(ends, 0.0, following[:-1]))
    # The next episode starts from its reset state (time 0), not from the last episode's terminal state.
    assert np.all(buffer.states[1:rows][ends, 1] == 0.0)
    # The cue is constant within an episode, and the observation shows it at t = 0 only.
    np.testing.assert_array_equal(buffer.states[:rows, :, 0] == buffer.observations[:rows, :, 0],
                                  buffer.states[:rows, :, 1] == 0.0)


def test_privileged_critic_learns_cue_recall_faster_than_the_plain_one():
    def mean_return(privileged_state_dim):
        returns = []
        for seed in (0, 1, 2):
            model = cue_model(seed, privileged_state_dim).learn(600)
            mean, _ = evaluate_policy(model, make_vec_env(PrivilegedCueRecallEnv, seed=123), n_eval_episodes=20)
            returns.append(mean)
        return float(np.mean(returns))

    # Measured: plain critics -8.4, -5.1, -1.6 at 600 steps (the critic must first learn to remember the cue);
    # with the cue and the clock in their input the critics are exact at once and the actors recall (~0).
    assert mean_return(2) > -1.0
    assert mean_return(0) < -2.5


def test_the_actor_acts_and_exports_without_any_privileged_state(tmp_path):
    from cue_recall import CueRecallEnv

    model = cue_model(0).learn(200)
    folder = export_policy(model, tmp_path / "agent")
    policy = load_exported_policy(folder)
    assert policy.privileged_state_dim == 2  # the critics travel with the weights ...
    env = CueRecallEnv()  # ... but acting needs the observation alone (this env gives no privileged state)
    obs, _ = env.reset(seed=3)
    state, start = None, np.array([True])
    for _ in range(3):
        exported, state_exported = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        original, state = model.predict(obs, state=state, episode_start=start, deterministic=True)
        np.testing.assert_allclose(exported, original, rtol=1e-6)
        obs, *_ = env.step(original)
        start = np.array([False])


def test_save_load_round_trip_keeps_the_privileged_critics(tmp_path):
    model = cue_model(1, policy_kwargs=dict(critic_memory=False)).learn(150)
    model.save(tmp_path / "model.zip")
    loaded = RecurrentTD3.load(tmp_path / "model.zip", env=make_vec_env(PrivilegedCueRecallEnv, seed=5))
    assert loaded.privileged_state_dim == 2 and not loaded.policy.critic.use_memory
    for name, tensor in model.policy.state_dict().items():
        assert th.equal(tensor, loaded.policy.state_dict()[name]), name
    loaded.learn(40)  # trains on: the buffer and the collection read the states again


def test_a_state_only_critic_has_no_memory_and_learns():
    model = cue_model(2, policy_kwargs=dict(critic_memory=False))
    assert len(model.policy.critic.memories) == 0
    before = {k: v.clone() for k, v in model.critic.state_dict().items()}
    model.learn(150)
    assert any(not th.equal(v, model.critic.state_dict()[k]) for k, v in before.items())


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(policy_kwargs=dict(privileged_state_dim=-1)), "privileged_state_dim=-1 must be an integer >= 0"),
    (dict(privileged_state_dim=0, policy_kwargs=dict(critic_memory=False)), "needs a privileged state"),
])
def test_bad_settings_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        cue_model(0, **kwargs)


def test_an_env_without_privileged_state_is_a_clear_error():
    from cue_recall import CueRecallEnv

    model = RecurrentTD3("MlpLstmPolicy", make_vec_env(CueRecallEnv, seed=0), learning_starts=10,
                         policy_kwargs=dict(features_dim=8, rnn_hidden_size=8, net_arch=[8], privileged_state_dim=2))
    with pytest.raises(ValueError, match=r"info\['privileged_state'\]"):
        model.learn(20)


def test_the_plume_env_batched_feeds_its_privileged_state_to_the_buffer():
    """PlumeTrackingVecEnv under a VecMonitor (how training runs): the stored s_t are the wrapper's, reset infos and
    clock included."""
    from sb3_plume.envs.wrappers import PRIVILEGED_STATE_NAMES
    from sb3_plume.experiments.training import make_training_env

    env = make_training_env(2.0, seed=0, env_kwargs={"max_episode_seconds": 60}, n_envs=2,
                            env_wrapper=["sb3_plume.envs.wrappers.PrivilegedState"])
    model = RecurrentTD3("MlpLstmPolicy", env, learning_starts=10**9, train_freq=(8, "step"), seed=0,
                         policy_kwargs=dict(net_arch=[8], features_dim=8, rnn_hidden_size=8,
                                            privileged_state_dim=len(PRIVILEGED_STATE_NAMES)))
    model.learn(300)
    buffer, rows = model.replay_buffer, model.replay_buffer.pos
    time_left = buffer.states[:rows, :, PRIVILEGED_STATE_NAMES.index("time_left")]
    following = buffer.next_states[:rows, :, PRIVILEGED_STATE_NAMES.index("time_left")]
    ends = buffer.dones[:rows - 1].astype(bool)
    inside = ~ends
    # One 1-s step of a 60-s episode inside an episode, and s_{t+1} is the next row's s_t ...
    np.testing.assert_allclose((time_left - following)[:-1][inside], 1 / 60, atol=1e-5)
    np.testing.assert_allclose(time_left[1:][inside], following[:-1][inside], atol=1e-6)
    # ... while after a done the next episode starts from its own reset state (the base VecEnv's reset_infos):
    # its clock is full again, not the last episode's terminal state.
    assert ends.any()
    assert np.all(time_left[1:][ends] > following[:-1][ends])
