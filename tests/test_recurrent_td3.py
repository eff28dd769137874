"""RecurrentTD3 / RDPG as SB3 algorithms: predict contract, evaluation, saving, seeding, options."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import EvalCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_plume.recurrent_td3 import RDPG, EpisodicReplayBuffer, RecurrentTD3, export_policy, load_exported_policy

TINY = dict(features_dim=8, rnn_hidden_size=8, net_arch=[8])


def make_model(algo=RecurrentTD3, n_envs: int = 1, seed: int = 0, **kwargs) -> RecurrentTD3:
    kwargs.setdefault("policy_kwargs", TINY)
    kwargs.setdefault("learning_starts", 20)
    kwargs.setdefault("batch_size", 4)
    if n_envs > 1:
        kwargs.setdefault("train_freq", (10, "step"))
    kwargs.setdefault("action_noise", NormalActionNoise(np.zeros(1), 0.2 * np.ones(1)))
    env = make_vec_env(CueRecallEnv, n_envs=n_envs, seed=seed)
    return algo("MlpLstmPolicy", env, seed=seed, **kwargs)


def rollout_actions(policy_or_model, n_steps: int = 25, seed: int = 7) -> np.ndarray:
    """Deterministic actions over two-and-a-half episodes, threading state and episode starts."""
    env = CueRecallEnv()
    obs, _ = env.reset(seed=seed)
    state, episode_start, actions = None, np.array([True]), []
    for _ in range(n_steps):
        action, state = policy_or_model.predict(obs[None], state=state, episode_start=episode_start, deterministic=True)
        actions.append(action)
        obs, _, terminated, truncated, _ = env.step(action[0])
        episode_start = np.array([terminated or truncated])
        if terminated or truncated:
            obs, _ = env.reset()
    return np.concatenate(actions)


@pytest.fixture(scope="module")
def trained() -> RecurrentTD3:
    return make_model().learn(100)


def test_predict_contract(trained):
    obs = np.zeros((3, 2), dtype=np.float32)
    action, state = trained.predict(obs)
    assert action.shape == (3, 1) and len(state) == 2
    assert all(s.shape == (1, 3, 8) for s in state)
    # None means an empty history, which is what episode_start resets to.
    action_again, _ = trained.predict(obs, state=state, episode_start=np.ones(3, dtype=bool))
    np.testing.assert_allclose(action, action_again, atol=1e-6)
    # The returned state has consumed (o_t, a_t): it changes what comes next.
    zero_state = tuple(np.zeros_like(s) for s in state)
    assert not np.allclose(state[0], zero_state[0])
    single_action, single_state = trained.predict(obs[0])
    assert single_action.shape == (1,) and single_state[0].shape == (1, 1, 8)


def test_online_memory_equals_replayed_memory():
    # Random warm-up actions plus noise: the memory must consume exactly what the buffer stores.
    model = make_model(learning_starts=1_000)
    model.learn(10)  # one CueRecall episode, no training
    episode = model._time_major(model.replay_buffer.sample(1))  # the networks are time-major
    with th.no_grad():
        replayed = model.actor.memory_sequence(episode.observations, episode.actions)[-1, 0]
    assert model._last_rnn_states is not None
    th.testing.assert_close(model._last_rnn_states[0][-1, 0], replayed, atol=1e-5, rtol=1e-5)


def test_collected_actions_follow_the_replayed_history():
    # Without noise, warm-up or updates, each stored action is the actor's output on the replayed
    # memory of the steps before it: acting and training see the same h_t (no off-by-one).
    model = make_model(learning_starts=0, action_noise=None, gradient_steps=0)
    model.learn(20)
    data = model._time_major(model.replay_buffer.sample(4))
    with th.no_grad():
        memory = model.actor.memory_sequence(data.observations, data.actions)[:-1]
        replayed_actions = model.actor(data.observations, memory)
    th.testing.assert_close(replayed_actions, data.actions, atol=1e-5, rtol=1e-5)


def test_evaluate_policy_and_eval_callback_carry_the_memory(trained, tmp_path):
    mean, _ = evaluate_policy(trained, make_vec_env(CueRecallEnv, seed=1), n_eval_episodes=4)
    # The same four episodes by hand, the state threaded through predict: SB3's evaluation must pass the state and
    # the episode starts on, or the actor would act from an empty history at every step and score otherwise.
    env, returns = CueRecallEnv(), []
    for episode in range(4):
        obs, _ = env.reset(seed=1 if episode == 0 else None)
        state, start, done, total = None, np.array([True]), False, 0.0
        while not done:
            action, state = trained.predict(obs[None], state=state, episode_start=start, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action[0])
            total, done, start = total + reward, terminated or truncated, np.array([False])
        returns.append(total)
    assert mean == pytest.approx(np.mean(returns), rel=1e-5)
    eval_callback = EvalCallback(make_vec_env(CueRecallEnv, seed=2), n_eval_episodes=2, eval_freq=30,
                                 log_path=str(tmp_path), best_model_save_path=str(tmp_path))  # fmt: skip
    make_model().learn(60, callback=eval_callback)
    # Two evaluations (at steps 30 and 60) of two whole episodes each, and the best model saved.
    assert np.load(tmp_path / "evaluations.npz")["ep_lengths"].tolist() == [[10, 10], [10, 10]]
    assert (tmp_path / "best_model.zip").exists()


def test_save_load_gives_identical_actions(trained, tmp_path):
    trained.save(tmp_path / "model")
    loaded = RecurrentTD3.load(tmp_path / "model", device="cpu")
    np.testing.assert_array_equal(rollout_actions(trained), rollout_actions(loaded))
    assert "_last_rnn_states" not in loaded.__dict__ or loaded._last_rnn_states is None


def test_export_import_gives_identical_actions(trained, tmp_path):
    folder = export_policy(trained, tmp_path / "exported", env_id="CueRecall")
    assert sorted(p.name for p in folder.iterdir()) == ["manifest.json", "policy.pt"]
    policy = load_exported_policy(folder)
    np.testing.assert_array_equal(rollout_actions(trained), rollout_actions(policy))


def test_replay_buffer_save_load_and_resume(trained, tmp_path):
    trained.save(tmp_path / "model")
    trained.save_replay_buffer(tmp_path / "buffer")
    loaded = RecurrentTD3.load(tmp_path / "model", env=make_vec_env(CueRecallEnv, seed=3))
    loaded.load_replay_buffer(tmp_path / "buffer")
    assert isinstance(loaded.replay_buffer, EpisodicReplayBuffer)
    assert loaded.replay_buffer.n_episodes == trained.replay_buffer.n_episodes
    n_updates = loaded._n_updates
    loaded.learn(30, reset_num_timesteps=False)
    assert loaded._n_updates > n_updates and loaded.replay_buffer.n_episodes > trained.replay_buffer.n_episodes


def test_seeded_runs_are_identical():
    first, second = make_model(seed=5).learn(60), make_model(seed=5).learn(60)
    for p1, p2 in zip(first.policy.parameters(), second.policy.parameters(), strict=True):
        th.testing.assert_close(p1, p2, rtol=0, atol=0)


def test_rdpg_is_one_critic_without_smoothing():
    model = make_model(RDPG).learn(60)
    assert len(model.critic.q_networks) == 1 and len(model.critic_target.q_networks) == 1
    assert model.policy_delay == 1 and model.target_policy_noise == 0.0
    assert model._n_updates > 0
    # The caller's policy_kwargs are left as they were: a RecurrentTD3 built from them keeps its twin critics.
    assert "n_critics" not in TINY
    assert len(make_model().critic.q_networks) == 2


def test_rdpg_takes_recurrent_td3s_keywords_and_refuses_the_ones_it_fixes(tmp_path):
    from sb3_plume.experiments.settings import accepted_keys

    model = make_model(RDPG, monte_carlo_weight=0.5, critic_warmup_steps=3, sequence_length=4, burn_in=2)
    assert model.replay_buffer.return_discount == model.gamma and model.replay_buffer.sequence_length == 4
    model.learn(60)
    model.save(tmp_path / "rdpg")
    loaded = RDPG.load(tmp_path / "rdpg")
    assert (loaded.monte_carlo_weight, loaded.critic_warmup_steps, len(loaded.critic.q_networks)) == (0.5, 3, 1)
    with pytest.raises(ValueError, match=r"RDPG fixes policy_delay=1, target_policy_noise=0.0; use RecurrentTD3"):
        make_model(RDPG, policy_delay=2, target_policy_noise=0.2)
    # The configs of `sb3_plume train --algo rdpg` accept the same keywords, less the fixed ones.
    assert accepted_keys("rtd3") - accepted_keys("rdpg") == set(RDPG.fixed_keywords)


def test_gru_option():
    model = make_model(policy_kwargs=dict(TINY, rnn_type="gru")).learn(60)
    assert isinstance(model.actor.memory.rnn, th.nn.GRU)
    _, state = model.predict(np.zeros((2, 2), dtype=np.float32))
    assert len(state) == 1 and state[0].shape == (1, 2, 8)
    assert model._n_updates > 0


def test_several_envs_and_shared_critic_rnn():
    model = make_model(n_envs=2, policy_kwargs=dict(TINY, share_critic_rnn=True)).learn(80)
    assert len(model.critic.memories) == 1 and model._n_updates > 0
    with pytest.raises(ValueError, match="step-based train_freq"):
        make_model(n_envs=2, train_freq=(1, "episode"))


def test_clear_errors():
    with pytest.raises(ValueError, match="Box"):
        RecurrentTD3("MlpLstmPolicy", gym.make("CartPole-v1"))
    with pytest.raises(ValueError, match="RecurrentTD3Policy"):
        RecurrentTD3(TD3.policy_aliases["MlpPolicy"], make_vec_env(CueRecallEnv))
    with pytest.raises(ValueError, match="unknown"):
        RecurrentTD3("MlpPolicy", make_vec_env(CueRecallEnv))


def test_progress_bar_and_tensorboard(tmp_path):
    model = make_model(tensorboard_log=str(tmp_path))
    model.learn(40, progress_bar=True)
    assert any(tmp_path.rglob("events.out.tfevents*"))


def test_a_float16_model_loads_on_a_cpu_to_act_and_refuses_only_to_train_there(tmp_path):
    """fp16 autocast needs CUDA to train, but a model trained with it must load anywhere for evaluation."""
    model = make_model(autocast="float16", learning_starts=10)
    model.save(tmp_path / "fp16.zip")
    loaded = RecurrentTD3.load(tmp_path / "fp16.zip", device="cpu")
    action, _ = loaded.predict(np.zeros(loaded.observation_space.shape, dtype=np.float32), episode_start=[True])
    assert action.shape == loaded.action_space.shape
    with pytest.raises(ValueError, match="autocast='float16' needs a CUDA device to train"):
        model.learn(60)
