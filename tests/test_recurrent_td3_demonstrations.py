"""Demonstrations in RecurrentTD3: storage, batch mixing, behaviour cloning through the memory, errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_plume.recurrent_td3 import RecurrentTD3
from sb3_plume.recurrent_td3.type_aliases import Demonstration

th.set_num_threads(1)
EXPERT_GAIN = 0.8  # the expert answers 0.8 * cue: inside tanh's range, return -10 * 0.2**2 = -0.4


def cue_model(seed: int = 0, **kwargs) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", make_vec_env(CueRecallEnv, n_envs=1, seed=seed), learning_rate=3e-3,
                        gamma=0.5, policy_delay=1, seed=seed,
                        policy_kwargs=dict(features_dim=32, rnn_hidden_size=32, net_arch=[32]), **kwargs)


def expert_demonstrations(n: int, seed: int = 0) -> list[Demonstration]:
    """Episodes of the CueRecall expert, which remembers the cue of the first step."""
    env, demos = CueRecallEnv(), []
    for k in range(n):
        obs, _ = env.reset(seed=seed + k)
        cue = obs[0]
        observations, actions, rewards, terminated = [obs], [], [], False
        while not terminated:
            action = np.array([EXPERT_GAIN * cue], dtype=np.float32)
            obs, reward, terminated, _, _ = env.step(action)
            observations.append(obs)
            actions.append(action)
            rewards.append(reward)
        demos.append(Demonstration(np.array(observations), np.array(actions), np.array(rewards), True, False))
    return demos


def test_demonstrations_are_stored_as_episodes_with_their_end():
    model = cue_model()
    demos = expert_demonstrations(3)
    cut = Demonstration(demos[0].observations[:5], demos[0].actions[:4], demos[0].rewards[:4], False, True)
    assert model.add_demonstrations([*demos, cut]) == 34
    buffer = model.demonstration_buffer
    assert buffer is not None and buffer.n_episodes == 4 and buffer.n_envs == 1
    np.testing.assert_allclose(buffer.actions[:10, 0, 0], demos[0].actions[:, 0])  # [-1, 1] action space: unscaled
    assert buffer.dones[9, 0] and not buffer.timeouts[9, 0]  # terminal: no bootstrap
    assert buffer.dones[33, 0] and buffer.timeouts[33, 0]  # time limit: bootstrapped
    assert model.replay_buffer.size() == 0  # the agent's own buffer is untouched


def test_a_batch_holds_the_stated_share_of_demonstrations():
    model = cue_model(demonstration_fraction=0.25)
    # The agent's own episodes: a random policy whose cue observations are marked 0.5 instead of +-1.
    env = CueRecallEnv()
    for k in range(5):
        env.reset(seed=k)
        for t in range(10):
            obs = np.array([[0.5 if t == 0 else 0.0, float(t == 0)]], dtype=np.float32)
            model.replay_buffer.add(obs, np.zeros((1, 2), np.float32), np.zeros((1, 1), np.float32), np.zeros(1),
                                    np.array([t == 9]), [{}])
    batch, is_demo = model._sample_batch(16)
    assert is_demo is None  # no demonstrations stored yet: the replay buffer alone
    model.add_demonstrations(expert_demonstrations(4))
    batch, is_demo = model._sample_batch(16)
    assert is_demo.tolist() == [0.0] * 12 + [1.0] * 4
    first_obs = batch.observations[:, 0, 0].abs().tolist()
    assert first_obs == [0.5] * 12 + [1.0] * 4


def test_behaviour_cloning_teaches_the_memory_to_recall_the_cue():
    # Imitation alone, no environment step: the actor must carry the cue through its LSTM to copy the expert.
    model = cue_model(bc_weight=5.0, demonstration_fraction=1.0, batch_size=16)
    model.add_demonstrations(expert_demonstrations(40))
    untrained, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    model.pretrain_on_demonstrations(300)
    cloned, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    assert untrained < -5.0 and cloned > -2.0, (untrained, cloned)


def test_demonstrations_are_not_saved_with_the_model(tmp_path):
    model = cue_model(demonstration_fraction=0.5, bc_weight=0.4)
    model.add_demonstrations(expert_demonstrations(2))
    model.save(tmp_path / "model.zip")
    loaded = RecurrentTD3.load(tmp_path / "model.zip")
    assert loaded.demonstration_buffer is None
    assert loaded.demonstration_fraction == 0.5 and loaded.bc_weight == 0.4


@pytest.mark.parametrize("kwargs, match", [
    (dict(demonstration_fraction=1.5), "demonstration_fraction=1.5 must be in"),
    (dict(bc_weight=-1.0), "bc_weight=-1.0 must be >= 0"),
    (dict(demonstration_buffer_size=0), "demonstration_buffer_size=0 must be an integer >= 1"),
])
def test_bad_demonstration_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        cue_model(**kwargs)


def test_bad_demonstrations_are_refused():
    model = cue_model()
    good = expert_demonstrations(1)[0]
    with pytest.raises(ValueError, match="demonstration 0: needs T >= 1 actions"):
        model.add_demonstrations([good._replace(observations=good.observations[:-1])])
    with pytest.raises(ValueError, match=r"demonstration 0: actions must lie in the action space"):
        model.add_demonstrations([good._replace(actions=good.actions * 3)])
    with pytest.raises(ValueError, match="demonstration 0: observations and rewards must be finite"):
        model.add_demonstrations([good._replace(rewards=np.full(10, np.nan))])
    with pytest.raises(ValueError, match="needs demonstrations: call add_demonstrations first"):
        model.pretrain_on_demonstrations(10)
