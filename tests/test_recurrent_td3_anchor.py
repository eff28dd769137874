"""RL fine-tuning anchored to a frozen actor: the pull back, its decay, its persistence and its errors."""

from __future__ import annotations

import pytest
import torch as th
from cue_recall import CueRecallEnv

from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(**kwargs) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), batch_size=8, learning_starts=30, seed=0, policy_delay=1,
                        learning_rate=3e-3, policy_kwargs=dict(net_arch=[16], features_dim=16, rnn_hidden_size=16),
                        **kwargs)


def actor_distance(model: RecurrentTD3) -> float:
    """Summed squared difference between the actor's weights and the anchor's."""
    weights = model.actor.state_dict()
    assert model._anchor_weights is not None
    return sum(float(((weights[k].cpu() - v) ** 2).sum()) for k, v in model._anchor_weights.items())


def test_a_strong_anchor_keeps_the_actor_nearer_the_anchor_than_none():
    distances = {}
    for weight in (0.0, 1000.0):
        model = small_model(anchor_weight=weight)
        model.set_anchor_policy()
        model.learn(400)
        distances[weight] = actor_distance(model)
    assert distances[0.0] > 0
    assert distances[1000.0] < 0.5 * distances[0.0]


def test_the_anchor_weight_falls_linearly_after_the_critic_warmup():
    model = small_model(anchor_weight=2.0, anchor_decay_steps=10, critic_warmup_steps=4)
    for updates, expected in ((0, 2.0), (4, 2.0), (9, 1.0), (14, 0.0), (30, 0.0)):
        model._n_updates = updates
        assert model.current_anchor_weight() == pytest.approx(expected)
    constant = small_model(anchor_weight=0.5)
    constant._n_updates = 10_000
    assert constant.current_anchor_weight() == 0.5


def test_the_anchor_survives_save_and_load_and_stays_frozen(tmp_path):
    model = small_model(anchor_weight=1.0)
    model.set_anchor_policy()
    anchor = {k: v.clone() for k, v in model._anchor_weights.items()}
    model.learn(100)
    model.save(tmp_path / "model")
    loaded = RecurrentTD3.load(tmp_path / "model", env=CueRecallEnv())
    assert (loaded.anchor_weight, loaded.anchor_decay_steps) == (1.0, 0)
    assert all(th.equal(anchor[k], v) for k, v in loaded._anchor_weights.items())
    loaded.learn(100)  # the anchor module is rebuilt from its weights and trains nothing
    assert all(th.equal(anchor[k], v.cpu()) for k, v in loaded._anchor().state_dict().items())


def test_an_anchor_weight_without_an_anchor_policy_is_a_clear_error():
    model = small_model(anchor_weight=1.0)
    with pytest.raises(ValueError, match=r"anchor_weight=1.0 needs an anchor policy: call set_anchor_policy\(\)"):
        model.learn(50)


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(anchor_weight=-1.0), "anchor_weight=-1.0 must be a finite number >= 0"),
    (dict(anchor_weight=float("nan")), "anchor_weight=nan must be a finite number >= 0"),
    (dict(anchor_weight=True), "anchor_weight=True must be a finite number >= 0"),
    (dict(anchor_decay_steps=-5), "anchor_decay_steps=-5 must be an integer >= 0"),
    (dict(anchor_decay_steps=1.5), "anchor_decay_steps=1.5 must be an integer >= 0"),
])
def test_bad_anchor_values_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        small_model(**kwargs)
