"""RecurrentTD3 and RDPG run end to end on the package's PlumeTracking env (smoke test)."""

from __future__ import annotations

import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import NormalActionNoise

import sb3_plume  # noqa: F401  (registers the env)
from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3

ENV_ID = "sb3_plume/PlumeTracking-v0"


@pytest.mark.parametrize("algo", [RecurrentTD3, RDPG])
def test_runs_on_plume_tracking(algo):
    env = make_vec_env(ENV_ID, n_envs=1, seed=0)
    model = algo(
        "MlpLstmPolicy",
        env,
        gamma=0.9,
        learning_starts=0,
        batch_size=4,
        action_noise=NormalActionNoise(np.zeros(1), 0.111 * np.ones(1)),  # the paper's 10 degrees
        policy_kwargs=dict(features_dim=16, rnn_hidden_size=16, net_arch=[16]),
        seed=0,
    )
    model.learn(400)
    assert model._n_updates >= 1 and model.replay_buffer.n_episodes >= 1
    mean_return, _ = evaluate_policy(model, env, n_eval_episodes=1)
    assert np.isfinite(mean_return)
