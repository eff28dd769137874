"""The optional pre-tanh penalty shrinks the actor's pre-activations, and only when asked for.

On the plume task an unpenalised actor drifted to pre-tanh values of -20 to -45, where tanh passes no
gradient (it circled in place for good); here the penalty's effect is measured on CueRecall.
"""

from __future__ import annotations

import pytest
from cue_recall import CueRecallEnv

from sb3_plume.recurrent_td3 import RecurrentTD3


def mean_pre_tanh_after_training(actor_regularization: float) -> tuple[float, RecurrentTD3]:
    model = RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), batch_size=8, learning_starts=100, seed=3,
                         learning_rate=3e-3, actor_regularization=actor_regularization,
                         policy_kwargs=dict(net_arch=[16], features_dim=16, rnn_hidden_size=16))
    model.learn(800)
    return model.logger.name_to_value["train/actor_pre_tanh_abs"], model


def test_penalty_keeps_pre_activations_moderate():
    free, _ = mean_pre_tanh_after_training(0.0)
    penalised, _ = mean_pre_tanh_after_training(0.1)
    assert penalised < 0.5 * free


def test_negative_weight_is_rejected():
    with pytest.raises(ValueError, match="actor_regularization=-1.0 must be >= 0"):
        RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), actor_regularization=-1.0)
