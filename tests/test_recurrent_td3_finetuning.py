"""Fine-tuning a pretrained actor: critic-only warm-up updates, and the policy's actor learning-rate scale."""

from __future__ import annotations

import pytest
import torch as th
from cue_recall import CueRecallEnv

from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)


def small_model(policy_kwargs=None, **kwargs) -> RecurrentTD3:
    policy_kwargs = dict(net_arch=[16], features_dim=16, rnn_hidden_size=16, **(policy_kwargs or {}))
    return RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), batch_size=8, learning_starts=30, seed=0, policy_delay=1,
                        policy_kwargs=policy_kwargs, **kwargs)


def snapshot(module: th.nn.Module) -> dict[str, th.Tensor]:
    return {name: tensor.clone() for name, tensor in module.state_dict().items()}


def changed(before: dict[str, th.Tensor], module: th.nn.Module) -> bool:
    return any(not th.equal(before[name], tensor) for name, tensor in module.state_dict().items())


def test_the_first_updates_train_the_critics_only_then_the_actor_follows():
    model = small_model(critic_warmup_steps=5)
    model.learn(60)  # 3 collected episodes after learning_starts: 3 updates, all inside the warm-up
    assert model._n_updates == 3
    actor, actor_target, critic, critic_target = (snapshot(m) for m in (
        model.actor, model.actor_target, model.critic, model.critic_target))
    model.learn(20, reset_num_timesteps=False)  # updates 4 and 5: still warm-up
    assert model._n_updates == 5
    assert not changed(actor, model.actor) and not changed(actor_target, model.actor_target)
    assert changed(critic, model.critic) and changed(critic_target, model.critic_target)
    model.learn(20, reset_num_timesteps=False)  # updates 6 and 7: the actor learns again
    assert changed(actor, model.actor) and changed(actor_target, model.actor_target)


def test_the_actor_learning_rate_is_scaled_through_the_lr_updates():
    model = small_model(learning_rate=1e-3, policy_kwargs=dict(actor_lr_scale=0.1))
    # The policy builds the actor's optimizer at its own rate, and every update keeps the scale.
    assert [group["lr"] for group in model.actor.optimizer.param_groups] == pytest.approx([1e-4])
    model.learning_rate, model.lr_schedule = 2e-3, lambda _: 2e-3
    model.learn(60)
    assert [group["lr"] for group in model.actor.optimizer.param_groups] == pytest.approx([2e-4])
    assert [group["lr"] for group in model.critic.optimizer.param_groups] == pytest.approx([2e-3])


def test_the_settings_survive_save_and_load(tmp_path):
    model = small_model(policy_kwargs=dict(actor_lr_scale=0.25, max_grad_norm=None), critic_warmup_steps=7)
    model.save(tmp_path / "model")
    loaded = RecurrentTD3.load(tmp_path / "model")
    assert (loaded.policy.actor_lr_scale, loaded.policy.max_grad_norm, loaded.critic_warmup_steps) == (0.25, None, 7)


@pytest.mark.parametrize(("kwargs", "message"), [
    (dict(policy_kwargs=dict(actor_lr_scale=0.0)), r"actor_lr_scale=0.0 must be a number in \(0, 10\]"),
    (dict(policy_kwargs=dict(max_grad_norm=0)), r"max_grad_norm=0 must be None \(no clip\) or a number > 0"),
    (dict(critic_warmup_steps=-1), "critic_warmup_steps=-1 must be an integer >= 0"),
    (dict(critic_warmup_steps=2.5), "critic_warmup_steps=2.5 must be an integer >= 0"),
    (dict(critic_warmup_steps=float("inf")), "critic_warmup_steps=inf must be an integer >= 0"),
    (dict(policy_kwargs=dict(actor_lr_scale="fast")), "actor_lr_scale='fast' must be a number in"),
])
def test_bad_values_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        small_model(**kwargs)
