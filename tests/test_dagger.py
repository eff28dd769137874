"""DAgger for the recurrent actor: shadowing labels, executed-action memory, learning a memory task, errors."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from cue_recall import CueRecallEnv
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_plume.imitation.dagger import (
    DaggerSettings,
    RelabelledEpisode,
    dagger,
    fit_actor,
    rollout_relabelled,
    weight_tail,
)
from sb3_plume.recurrent_td3 import RecurrentTD3

th.set_num_threads(1)
GAIN = 0.8  # the expert answers 0.8 * cue (inside tanh's range): return -10 * 0.2**2 = -0.4


class CueExpert:
    """Remembers the cue of the first observation; counts its calls, as a navigator's timers would."""

    def reset(self, obs, info):
        self.cue, self.calls = float(obs[0]), 0

    def act(self, obs, info):
        self.calls += 1
        return np.array([GAIN * self.cue], dtype=np.float32)


def cue_model(seed: int = 0) -> RecurrentTD3:
    return RecurrentTD3("MlpLstmPolicy", make_vec_env(CueRecallEnv, n_envs=1, seed=seed), learning_rate=3e-3,
                        seed=seed, policy_kwargs=dict(features_dim=32, rnn_hidden_size=32, net_arch=[32]))


def test_with_the_expert_always_acting_the_executed_actions_are_the_labels():
    model, expert = cue_model(), CueExpert()
    episodes = rollout_relabelled(model, expert, CueRecallEnv(), [1, 2, 3], 1.0, np.random.default_rng(0))
    assert [len(e.actions) for e in episodes] == [10, 10, 10]
    for episode in episodes:
        np.testing.assert_array_equal(episode.actions, episode.labels)
        np.testing.assert_allclose(episode.labels[:, 0], GAIN * episode.observations[0, 0])
        assert episode.observations.shape == (11, 2)
    assert expert.calls == 10  # asked at every step of the last episode


def test_with_the_agent_acting_its_memory_reads_its_own_actions_as_in_predict():
    model = cue_model()
    [episode] = rollout_relabelled(model, CueExpert(), CueRecallEnv(), [4], 0.0, np.random.default_rng(0))
    state, start = None, np.ones(1, dtype=bool)
    for t in range(len(episode.actions)):
        action, state = model.predict(episode.observations[t], state=state, episode_start=start)
        start = np.zeros(1, dtype=bool)
        np.testing.assert_allclose(episode.actions[t], action, atol=1e-6)
    np.testing.assert_allclose(episode.labels[:, 0], GAIN * episode.observations[0, 0])  # still labelled


def test_with_a_mixture_the_memory_advances_with_the_executed_action_whoever_chose_it():
    model = cue_model()
    episodes = rollout_relabelled(model, CueExpert(), CueRecallEnv(), [5, 6, 7, 8], 0.5, np.random.default_rng(1))
    policy, agent_steps, expert_steps = model.policy, 0, 0
    for episode in episodes:
        states = policy.initial_state(1)
        for t in range(len(episode.actions)):
            obs = th.as_tensor(episode.observations[t][None])
            with th.no_grad():
                own = policy.act(obs, states).numpy()[0]
                # Replaying the executed history must reproduce the agent's action wherever the agent acted.
                states = policy.advance(obs, th.as_tensor(episode.actions[t][None]), states)
            if np.allclose(episode.actions[t], own, atol=1e-6):
                agent_steps += 1
            else:
                np.testing.assert_allclose(episode.actions[t], episode.labels[t])  # the expert acted
                expert_steps += 1
    assert agent_steps > 5 and expert_steps > 5


def test_fit_actor_learns_labels_that_need_memory_from_random_executed_actions():
    # The executed actions are noise and the labels recall the cue of step 0: only a memory that reads the
    # whole executed history can fit them.
    model, rng = cue_model(), np.random.default_rng(0)
    episodes = _cue_episodes(64, rng)
    before, _ = evaluate_policy(model, model.get_env(), n_eval_episodes=10)
    loss = fit_actor(model, episodes, 300, batch_size=16, rng=rng)
    after, _ = evaluate_policy(model, model.get_env(), n_eval_episodes=10)
    assert loss < 0.02
    assert after > -1.0 > before  # memoryless best is -9; the expert's own return is -0.4
    for name, tensor in model.actor.state_dict().items():
        th.testing.assert_close(model.actor_target.state_dict()[name], tensor)


def _cue_episodes(k_episodes: int, rng: np.random.Generator) -> list[RelabelledEpisode]:
    env, episodes = CueRecallEnv(), []
    for k in range(k_episodes):
        obs, _ = env.reset(seed=k)
        observations = np.vstack([obs[None], np.zeros((10, 2), dtype=np.float32)])
        actions = rng.uniform(-1, 1, size=(10, 1)).astype(np.float32)
        episodes.append(RelabelledEpisode(observations, actions, np.full((10, 1), GAIN * obs[0], np.float32), False))
    return episodes


def _fitted_actor(episodes):
    model = cue_model()
    fit_actor(model, episodes, 20, batch_size=8, rng=np.random.default_rng(3))
    return model.actor.state_dict()


def test_fit_actor_weights_steps_and_ignores_labels_of_weight_zero():
    base = _cue_episodes(16, np.random.default_rng(0))
    ones = [RelabelledEpisode(e.observations, e.actions, e.labels, e.success, np.ones(10, np.float32)) for e in base]
    weights = np.r_[np.ones(5), np.zeros(5)].astype(np.float32)
    half = [RelabelledEpisode(e.observations, e.actions, e.labels, e.success, weights) for e in base]
    garbage = []
    for e in base:  # the labels of the zero-weight steps replaced by nonsense
        labels = e.labels.copy()
        labels[5:] = -0.9
        garbage.append(RelabelledEpisode(e.observations, e.actions, labels, e.success, weights))
    unweighted, with_ones = _fitted_actor(base), _fitted_actor(ones)
    for name in unweighted:  # weights of 1 are the unweighted fit, bit for bit
        assert th.equal(unweighted[name], with_ones[name]), name
    with_half, with_garbage = _fitted_actor(half), _fitted_actor(garbage)
    for name in with_half:
        assert th.equal(with_half[name], with_garbage[name]), name
    assert any(not th.equal(with_half[name], unweighted[name]) for name in unweighted)
    bad = [RelabelledEpisode(e.observations, e.actions, e.labels, e.success, np.full(10, -1.0, np.float32))
           for e in base[:1]]
    with pytest.raises(ValueError, match="weights must be 10 finite numbers >= 0"):
        fit_actor(cue_model(), bad, 1)


def test_weight_tail_weights_the_last_steps_on_top_of_given_weights_and_keeps_the_episode():
    [episode] = rollout_relabelled(cue_model(), CueExpert(), CueRecallEnv(), [2], 0.0, np.random.default_rng(0))
    assert episode.final_info is not None  # where and how it ended: what a reweight decides on
    tailed = weight_tail(episode, 5.0, 3)
    np.testing.assert_array_equal(tailed.weights, [1.0] * 7 + [5.0] * 3)
    assert episode.weights is None and tailed.labels is episode.labels
    stepped = RelabelledEpisode(episode.observations, episode.actions, episode.labels, episode.success,
                                np.full(10, 2.0, np.float32))
    np.testing.assert_array_equal(weight_tail(stepped, 5.0, 30).weights, np.full(10, 10.0))
    with pytest.raises(ValueError, match=r"tail weight=0.0 must be a positive finite number"):
        weight_tail(episode, 0.0, 3)
    with pytest.raises(ValueError, match=r"tail window=0 must be an integer in \[1, 1000000\]"):
        weight_tail(episode, 2.0, 0)


def test_dagger_adds_the_reweighted_rollouts_and_counts_them():
    rounds = []

    def reweight(episode):  # every other rollout, by the sign of its cue
        return weight_tail(episode, 4.0, 2) if episode.observations[0, 0] > 0 else episode

    dataset = dagger(cue_model(), CueExpert(), CueRecallEnv, DaggerSettings(iterations=1, episodes=8,
                                                                          gradient_steps=2, batch_size=4),
                     seed=0, log=rounds.append, reweight=reweight)
    weighted = [e for e in dataset if e.weights is not None]
    assert weighted and all(e.observations[0, 0] > 0 for e in weighted)
    assert all(e.weights[-1] == 4.0 and e.weights[0] == 1.0 for e in weighted)
    assert sum(r["reweighted"] for r in rounds) == len(weighted)


class DivergingCueRecallEnv(CueRecallEnv):
    """CueRecall whose plume 'diverges' at the reset of seed 3 and in the fifth step of seed 4."""

    def reset(self, *, seed=None, options=None):
        from sb3_plume.simulator import PlumeInstabilityError

        if seed == 3:
            raise PlumeInstabilityError("wind speed inf m/s in environment 0 (zeta=7.0)")
        self._diverge = seed == 4
        return super().reset(seed=seed, options=options)

    def step(self, action):
        from sb3_plume.simulator import PlumeInstabilityError

        if self._diverge and self._t == 4:
            raise PlumeInstabilityError("wind speed 52 m/s in environment 0 (zeta=7.0)")
        return super().step(action)


def test_rollouts_whose_plume_diverged_are_dropped_and_counted():
    episodes = rollout_relabelled(cue_model(), CueExpert(), DivergingCueRecallEnv(), [1, 3, 4, 5], 0.5,
                                  np.random.default_rng(0))
    assert len(episodes) == 2 and all(len(e.actions) == 10 for e in episodes)
    rounds = []
    dagger(cue_model(), CueExpert(), DivergingCueRecallEnv, DaggerSettings(iterations=0, episodes=8, gradient_steps=1,
                                                                          batch_size=2), seed=0, log=rounds.append)
    assert rounds[0]["episodes"] + rounds[0]["diverged"] == 8


def test_dagger_teaches_the_expert_on_the_agents_own_rollouts():
    model, rounds = cue_model(seed=1), []
    dataset = dagger(model, CueExpert(), CueRecallEnv, DaggerSettings(iterations=2, episodes=16, gradient_steps=150,
                                                                    batch_size=16), seed=0, log=rounds.append)
    assert [r["expert_probability"] for r in rounds] == [1.0, 0.5, 0.25]
    assert [r["dataset_episodes"] for r in rounds] == [16, 32, 48] and len(dataset) == 48
    mean_return, _ = evaluate_policy(model, model.get_env(), n_eval_episodes=10)
    assert mean_return > -1.0


def test_bad_settings_are_rejected_with_the_accepted_range():
    model = cue_model()
    with pytest.raises(ValueError, match=r"expert_probability=1.5 must be in \[0, 1\]"):
        rollout_relabelled(model, CueExpert(), CueRecallEnv(), [0], 1.5, np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"episodes=0 must be an integer in \[1, 1000000\]"):
        DaggerSettings(episodes=0).validate()
    with pytest.raises(ValueError, match=r"expert_decay=2 must be in \[0, 1\]"):
        DaggerSettings(expert_decay=2).validate()
    with pytest.raises(ValueError, match="at least one episode"):
        fit_actor(model, [], 10)
    empty = RelabelledEpisode(np.zeros((1, 2), np.float32), np.zeros((0, 1), np.float32), np.zeros((0, 1), np.float32),
                              False)
    with pytest.raises(ValueError, match="episode 0: needs T >= 1 actions"):
        fit_actor(model, [empty], 10)
    with pytest.raises(ValueError, match=r"observation_space has shape \(7,\) but the model's has \(2,\)"):
        wide = CueRecallEnv()
        wide.observation_space = gym.spaces.Box(-1.0, 1.0, shape=(7,), dtype=np.float32)
        rollout_relabelled(model, CueExpert(), wide, [0], 0.5, np.random.default_rng(0))


def test_fit_actor_steps_at_the_stated_rate_and_with_a_float16_gradient_scaler():
    model = cue_model()
    model.actor.optimizer.param_groups[0]["lr"] = 0.0  # what an exhausted schedule would leave behind
    # The scaler of autocast="float16" (CUDA in practice; its CPU twin has the same contract): it must be
    # updated after every step, or the second step fails.
    model.precision.grad_scaler = th.amp.GradScaler("cpu")
    episodes = rollout_relabelled(model, CueExpert(), CueRecallEnv(), [1, 2], 1.0, np.random.default_rng(0))
    before = {k: v.clone() for k, v in model.actor.state_dict().items()}
    fit_actor(model, episodes, 3, batch_size=2, rng=np.random.default_rng(0))
    assert [group["lr"] for group in model.actor.optimizer.param_groups] == [3e-3]
    assert any(not th.equal(before[k], v) for k, v in model.actor.state_dict().items())
    fit_actor(model, episodes, 1, batch_size=2, learning_rate=1e-4)
    assert model.actor.optimizer.param_groups[0]["lr"] == 1e-4


def test_a_trial_the_presearch_ended_has_no_steps_and_is_scored_as_the_evaluation_does():
    """The agent acts from the first detection: a zigzag that passed the source, or ran out of time, first ends it."""
    from sb3_plume.envs import PlumeTrackingEnv
    from sb3_plume.experiments.policies import NavigatorPolicy, build_navigator
    from sb3_plume.imitation.dagger import DAGGER_ENV_INDEX, presearch_outcome
    from sb3_plume.seeding import episode_seed

    env = PlumeTrackingEnv(zeta=5.0, max_episode_seconds=400.0, episodes={"random_source": True})
    outcomes = {}
    for seed in range(90000, 90020):  # these seeds hold both kinds (found by scanning them)
        _, info = env.reset(seed=seed)
        outcomes[seed] = presearch_outcome(env, info)
        if outcomes[seed] is not None:
            assert not info["detected"] and info["presearch_seconds"] > 0
            assert outcomes[seed] == (info["distance_to_source"] < 3.0)
            assert outcomes[seed] or info["time"] == pytest.approx(400.0)
    at_source = [s for s, o in outcomes.items() if o is True]
    out_of_time = [s for s, o in outcomes.items() if o is False]
    acting = [s for s, o in outcomes.items() if o is None]
    assert at_source and out_of_time and acting
    model = RecurrentTD3("MlpLstmPolicy", env, seed=0, policy_kwargs=dict(features_dim=8, rnn_hidden_size=8,
                                                                           net_arch=[8]))
    expert = NavigatorPolicy(build_navigator("surge-cast", wall_margin=6.0))
    seeds = [at_source[0], out_of_time[0], acting[0]]
    found, timed_out, acted = rollout_relabelled(model, expert, env, seeds, 1.0, np.random.default_rng(0))
    assert (len(found.actions), found.success) == (0, True)
    assert (len(timed_out.actions), timed_out.success) == (0, False)
    assert found.actions.shape == (0, 1) and found.observations.shape == (1, 5)
    assert len(acted.actions) >= 1
    # DAgger keeps them out of its dataset (fit_actor needs steps) and in its success rate.
    log = []
    dataset = dagger(model, expert, lambda: PlumeTrackingEnv(zeta=5.0, max_episode_seconds=60.0,
                                                             episodes={"random_source": True}),
                     DaggerSettings(iterations=0, episodes=12, gradient_steps=1, batch_size=2), seed=0,
                     log=log.append)
    short = PlumeTrackingEnv(zeta=5.0, max_episode_seconds=60.0, episodes={"random_source": True})
    ended = sum(presearch_outcome(short, short.reset(seed=episode_seed(0, DAGGER_ENV_INDEX, k))[1]) is not None
                for k in range(12))
    assert ended > 0  # in 60 s many zigzags meet no odour
    assert all(len(e.actions) for e in dataset) and len(dataset) == 12 - ended
    assert log[0]["episodes"] == 12
