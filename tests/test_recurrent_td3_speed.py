"""RecurrentTD3's speed levers: bf16 autocast, training windows, updates per episode, devices."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.logger import configure
from test_recurrent_td3 import TINY, make_model, rollout_actions
from test_recurrent_td3_memory import stateless_return, train_cue_recall

from sb3_plume.recurrent_td3 import RDPG, RecurrentTD3
from sb3_plume.recurrent_td3.precision import UpdatePrecision


def critic_loss_and_grads(model: RecurrentTD3, data) -> tuple[float, th.Tensor]:
    """The critic loss of one batch and its flattened gradient, computed as ``train`` does."""
    model.critic.optimizer.zero_grad()
    target = model._critic_targets(data)
    with model.precision.rnn():
        memories = [m[:-1] for m in model.critic.memory_sequences(data.observations, data.actions)]
    with model.precision.heads():
        current = [q.float() for q in model.critic(data.observations, data.actions, memories)]
    loss = sum(((q - target) ** 2 * data.mask).sum() for q in current) / data.mask.sum()
    loss.backward()
    return loss.item(), th.cat([p.grad.flatten() for p in model.critic.parameters()])


def test_bf16_loss_and_gradients_agree_with_fp32():
    model = make_model(policy_kwargs=dict(features_dim=32, rnn_hidden_size=32, net_arch=[32]), target_policy_noise=0.0)
    model.learn(300)
    data = model._time_major(model.replay_buffer.sample(16))
    model.precision = UpdatePrecision(None, "cpu")
    loss32, grad32 = critic_loss_and_grads(model, data)
    model.precision = UpdatePrecision("bfloat16", "cpu")
    loss16, grad16 = critic_loss_and_grads(model, data)
    # bf16 keeps 8 mantissa bits (relative rounding 2^-9 per op): the loss agrees within 3 %, and the
    # gradient points the same way (cosine > 0.99) with a norm within 5 %.
    assert abs(loss16 - loss32) <= 0.03 * abs(loss32)
    assert th.nn.functional.cosine_similarity(grad16, grad32, dim=0) > 0.99
    assert abs(grad16.norm() - grad32.norm()) <= 0.05 * grad32.norm()


def test_bf16_heads_loss_and_gradients_agree_with_fp32():
    model = make_model(policy_kwargs=dict(features_dim=32, rnn_hidden_size=32, net_arch=[32]), target_policy_noise=0.0)
    model.learn(300)
    data = model._time_major(model.replay_buffer.sample(16))
    model.precision = UpdatePrecision(None, "cpu")
    loss32, grad32 = critic_loss_and_grads(model, data)
    model.precision = UpdatePrecision("bfloat16+heads", "cpu")
    loss16, grad16 = critic_loss_and_grads(model, data)
    # Every matmul of the update in bf16 now, the losses still fp32: the same bounds as the recurrent passes.
    assert abs(loss16 - loss32) <= 0.03 * abs(loss32)
    assert th.nn.functional.cosine_similarity(grad16, grad32, dim=0) > 0.99
    assert abs(grad16.norm() - grad32.norm()) <= 0.05 * grad32.norm()


@pytest.mark.parametrize("heads", [False, True])
def test_train_runs_the_heads_in_bf16_only_with_the_heads_suffix(heads):
    model = make_model(autocast="bfloat16+heads" if heads else "bfloat16", learning_starts=20)
    model.learn(60)
    seen, losses = {}, []
    # A forward hook that returns a value replaces the output: record and return None.
    hooks = [module.register_forward_hook(lambda m, i, out, name=name: seen.setdefault(name, out.dtype) and None)
             for name, module in [("critic head", model.critic.q_networks[0].head[-1]),
                                  ("critic target head", model.critic_target.q_networks[-1].head[-1]),
                                  ("actor head", model.actor.head[0][-1]),
                                  ("actor target head", model.actor_target.head[0][-1])]]
    step = model._step
    model._step = lambda optimizer, module, loss: (losses.append(loss.dtype), step(optimizer, module, loss))[1]
    model.train(gradient_steps=2, batch_size=4)
    for hook in hooks:
        hook.remove()
    expected = th.bfloat16 if heads else th.float32
    assert seen and all(dtype == expected for dtype in seen.values()), seen
    assert losses and all(dtype == th.float32 for dtype in losses)  # the losses themselves stay fp32


def test_bf16_heads_keep_the_memory_in_bf16_and_update_as_with_fp32_memory():
    """Under ``autocast="bfloat16+heads"`` the RNN outputs reach the heads in bf16, skipping the fp32 round trip.

    The heads would cast an fp32 memory back to bf16, and bf16 -> fp32 -> bf16 is exact, so the update is the
    same as with fp32 memory tensors; only the copies are saved.
    """
    model = make_model(autocast="bfloat16+heads", learning_starts=20, policy_delay=1)
    model.learn(60)
    reference = copy.deepcopy(model)
    reference.precision.__class__ = type("FP32Memory", (UpdatePrecision,), {"fp32_memory": True})
    memory_dtypes, gradients = {}, {}
    for name, m in (("bf16 memory", model), ("fp32 memory", reference)):
        hook = m.critic.q_networks[0].register_forward_pre_hook(
            lambda module, args, name=name: memory_dtypes.setdefault(name, args[2].dtype) and None)
        grads, step = gradients.setdefault(name, []), m._step

        def recording_step(optimizer, module, loss, grads=grads, step=step):
            norm = step(optimizer, module, loss)
            grads.append(th.cat([p.grad.flatten() for p in module.parameters() if p.grad is not None]))
            return norm

        m._step = recording_step
        np.random.seed(0)  # noqa: NPY002 (the replay buffer samples with NumPy's global generator, as SB3's)
        th.manual_seed(0)
        m.train(gradient_steps=2, batch_size=4)
        hook.remove()
    assert memory_dtypes == {"bf16 memory": th.bfloat16, "fp32 memory": th.float32}
    assert len(gradients["bf16 memory"]) == 4  # critic and actor steps of two updates
    for fast, slow in zip(gradients["bf16 memory"], gradients["fp32 memory"], strict=True):
        # Bitwise equal on the machine this was written on; a bf16 rounding anywhere would differ by ~1e-3 of it.
        th.testing.assert_close(fast, slow, rtol=1e-5, atol=1e-8)
    for fast, slow in zip(model.policy.parameters(), reference.policy.parameters(), strict=True):
        th.testing.assert_close(fast, slow, rtol=1e-5, atol=1e-8)


def test_bf16_heads_learn_the_memory_task_and_reload(tmp_path):
    model = train_cue_recall(0, sequence_length=4, burn_in=9, batch_size=64, autocast="bfloat16+heads")
    mean_return, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    assert mean_return > -1.0
    assert all(p.dtype == th.float32 for p in model.policy.parameters())
    model.save(tmp_path / "model.zip")
    loaded = RecurrentTD3.load(tmp_path / "model.zip")
    assert loaded.autocast == "bfloat16+heads" and loaded.precision.autocast_heads
    np.testing.assert_array_equal(rollout_actions(model), rollout_actions(loaded))


def test_model_trained_in_bf16_saves_loads_and_predicts_in_fp32(tmp_path):
    model = make_model(autocast="bfloat16").learn(150)
    assert all(p.dtype == th.float32 for p in model.policy.parameters())  # fp32 master weights
    model.save(tmp_path / "model.zip")
    loaded = RecurrentTD3.load(tmp_path / "model.zip")
    assert loaded.autocast == "bfloat16"
    np.testing.assert_array_equal(rollout_actions(model), rollout_actions(loaded))
    assert all(v.dtype == th.float32 for s in loaded.critic.optimizer.state.values() for v in s.values()
               if isinstance(v, th.Tensor) and v.is_floating_point())


@pytest.mark.parametrize("autocast", [None, "bfloat16"])
def test_windows_with_burn_in_learn_the_memory_task(autocast):
    """4-step windows whose burn-in reaches back to t = 0 carry the cue into every window's loss."""
    model = train_cue_recall(0, sequence_length=4, burn_in=9, batch_size=64, autocast=autocast)
    mean_return, _ = evaluate_policy(model, make_vec_env(CueRecallEnv, seed=123), n_eval_episodes=20)
    assert mean_return > -1.0
    assert stateless_return(model) < -8.0


def test_gradient_steps_per_episode_sets_the_update_ratio():
    env = make_vec_env(CueRecallEnv, n_envs=3, seed=0)  # episodes of 10 steps in 3 envs
    model = RecurrentTD3("MlpLstmPolicy", env, policy_kwargs=TINY, batch_size=4, learning_starts=0,
                         train_freq=(4, "step"), gradient_steps_per_episode=0.5, seed=0)
    model.learn(300)  # 100 batched steps: 30 episodes
    assert model._episode_num == 30
    # Every episode after the first update adds half a step; the fraction carries over.
    assert 14 <= model._n_updates <= 15


@pytest.mark.parametrize(("kwargs", "match"), [
    (dict(autocast="fp8"), r"autocast='fp8' must be one of \[None, 'bfloat16', 'float16', 'auto', 'bfloat16\+heads'"),
    (dict(autocast="+heads"), "autocast='\\+heads' must be one of"),
    (dict(autocast=True), "autocast=True must be one of"),
    (dict(gradient_steps_per_episode=-1.0), "gradient_steps_per_episode=-1.0"),
    (dict(sequence_length=0), "sequence_length=0"),
])
def test_bad_speed_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RecurrentTD3("MlpLstmPolicy", CueRecallEnv(), device="cpu", **kwargs)


def test_the_targets_bootstrap_with_gamma_and_stop_at_terminal_steps():
    model = make_model(target_policy_noise=0.0)
    model.learn(60)
    data = model._time_major(model.replay_buffer.sample(8))
    model.gamma = 0.0  # targets are the rewards alone
    np.testing.assert_array_equal(model._critic_targets(data).numpy(), data.rewards.numpy())
    model.gamma = 0.9
    bootstrap = (model._critic_targets(data) - data.rewards).numpy()
    # CueRecall ends every episode in a terminal state: nothing is bootstrapped after it, something before it.
    assert np.all(bootstrap[data.dones.numpy() > 0] == 0)
    assert np.any(bootstrap[(data.dones.numpy() == 0) & (data.mask.numpy() > 0)] != 0)


@pytest.mark.skipif(not th.cuda.is_available(), reason="needs CUDA")
@pytest.mark.parametrize("dtype", [None, "bfloat16", "float16"])
def test_trains_on_cuda(dtype):
    model = RDPG("MlpLstmPolicy", CueRecallEnv(), policy_kwargs=TINY, batch_size=4, learning_starts=20,
                 device="cuda", autocast=dtype, seed=0)
    model.set_logger(configure(None, [""]))
    model.learn(100)
    assert model._n_updates > 0
    assert next(model.policy.parameters()).device.type == "cuda"
    action, _ = model.predict(np.zeros((1, 2), np.float32))
    assert np.isfinite(action).all()


@pytest.mark.parametrize("native", [True, False])
def test_auto_autocast_is_bf16_only_where_native_and_is_decided_again_after_load(tmp_path, monkeypatch, native):
    import warnings

    from sb3_plume.recurrent_td3 import precision as module

    monkeypatch.setattr(module, "native_bfloat16", lambda device: native)
    model = make_model(autocast="auto")
    with model.precision.rnn():
        assert (th.get_autocast_dtype("cpu") == th.bfloat16 and th.is_autocast_enabled("cpu")) is native
    assert module.resolve_autocast_dtype("auto", "cpu") == ("bfloat16" if native else None)
    model.save(tmp_path / "model.zip")
    monkeypatch.setattr(module, "native_bfloat16", lambda device: not native)  # another machine loads it
    loaded = RecurrentTD3.load(tmp_path / "model.zip")
    assert loaded.autocast == "auto"
    with loaded.precision.rnn():
        assert th.is_autocast_enabled("cpu") is (not native)
    # An explicit bf16 where it would be emulated says so; where it is native it stays quiet.
    monkeypatch.setattr(module, "native_bfloat16", lambda device: native)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        make_model(autocast="bfloat16").precision.check_device()  # before the first update, not when loaded
    emulated = [w for w in caught if "no native bf16" in str(w.message)]
    assert bool(emulated) is (not native)
    with pytest.raises(ValueError, match=r"autocast='bf16' must be one of \[None, 'bfloat16', 'float16', 'auto"):
        make_model(autocast="bf16")
