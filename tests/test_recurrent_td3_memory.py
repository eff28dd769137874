"""RecurrentTD3 really remembers: it solves CueRecall, which no memoryless policy can."""

from __future__ import annotations

import numpy as np
import pytest
from cue_recall import CueRecallEnv
from stable_baselines3 import TD3
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

from sb3_plume.recurrent_td3 import RecurrentTD3

BUDGET = 1_500  # env steps (150 episodes)
NOISE = NormalActionNoise(np.zeros(1), 0.3 * np.ones(1))


def train_cue_recall(seed: int, **kwargs) -> RecurrentTD3:
    env = make_vec_env(CueRecallEnv, n_envs=1, seed=seed)
    model = RecurrentTD3(
        "MlpLstmPolicy",
        env,
        learning_rate=3e-3,
        gamma=0.5,  # rewards are immediate: a short horizon makes the targets easy
        gradient_steps=4,
        policy_delay=1,
        action_noise=NOISE,
        policy_kwargs=dict(features_dim=32, rnn_hidden_size=32, net_arch=[32]),
        seed=seed,
        **kwargs,
    )
    return model.learn(BUDGET)


def stateless_return(model, n_episodes: int = 20) -> float:
    """Mean return when the recurrent state is dropped at every step."""
    env = CueRecallEnv()
    returns = []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=10_000 + episode)
        total, done = 0.0, False
        while not done:
            action, _ = model.predict(obs, state=None, deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(action)
            total += reward
            done = terminated or truncated
        returns.append(total)
    return float(np.mean(returns))


@pytest.mark.parametrize("seed", [0])
def test_recurrent_td3_recalls_the_cue(seed):
    model = train_cue_recall(seed)
    mean_return, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    assert mean_return > -1.0
    # The same weights without their state cannot recall: the memory, not the obs, solves the task.
    assert stateless_return(model) < -8.0


def test_plain_td3_cannot_recall_the_cue():
    env = make_vec_env(CueRecallEnv, n_envs=1, seed=0)
    model = TD3("MlpPolicy", env, learning_rate=3e-3, gamma=0.5, action_noise=NOISE, train_freq=(1, "episode"),
                gradient_steps=4, policy_kwargs=dict(net_arch=[32, 32]), seed=0)  # fmt: skip
    model.learn(BUDGET)
    mean_return, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    assert mean_return < -8.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_recurrent_td3_recalls_the_cue_across_seeds(seed):
    test_recurrent_td3_recalls_the_cue(seed)
