"""The evaluation protocol: seeded, worker-count independent, one path for navigators and SB3 models."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate, trial_seeds
from sb3_plume.experiments.policies import ModelPolicy, PolicySpec

QUICK = dict(episodes=4, zeta=2.0, max_seconds=120.0, progress=False, seed=11)


def numbers(result):
    return result.success_rate, result.mean_search_time, result.std_search_time, result.seeds, \
        [(t.outcome, t.end_time, t.trajectory) for t in result.trials]


def test_identical_for_identical_seeds_and_any_worker_count():
    one = evaluate(PolicySpec("moth"), EvaluationConfig(workers=1, **QUICK))
    again = evaluate(PolicySpec("moth"), EvaluationConfig(workers=1, **QUICK))
    two = evaluate(PolicySpec("moth"), EvaluationConfig(workers=2, **QUICK))
    assert numbers(one) == numbers(again) == numbers(two)
    other = evaluate(PolicySpec("moth"), EvaluationConfig(workers=1, **dict(QUICK, seed=12)))
    assert other.seeds != one.seeds


def test_trial_seeds_do_not_depend_on_the_number_of_trials():
    assert trial_seeds(5, 3) == trial_seeds(5, 10)[:3]


def test_summary_statistics_over_successes_only():
    result = evaluate(PolicySpec("zigzag"), EvaluationConfig(workers=1, **dict(QUICK, episodes=3, max_seconds=60.0)))
    times = [t.search_time for t in result.trials if t.success]
    assert result.successes == len(times)
    assert result.success_rate == len(times) / 3
    if times:
        assert result.mean_search_time == pytest.approx(np.mean(times))
    else:
        assert result.mean_search_time is None and result.std_search_time is None
    for trial in result.trials:
        assert (trial.search_time is None) != trial.success
        assert trial.trajectory[0] == pytest.approx((80.0, -40.0))


def test_random_start_and_source_are_seeded():
    config = EvaluationConfig(workers=1, start=None, source=None, **dict(QUICK, episodes=2, max_seconds=5.0))
    a, b = evaluate(PolicySpec("zigzag"), config), evaluate(PolicySpec("zigzag"), config)
    assert [(t.start, t.source) for t in a.trials] == [(t.start, t.source) for t in b.trials]
    assert a.trials[0].source != a.trials[1].source


@pytest.fixture(scope="module")
def td3_path(tmp_path_factory):
    from stable_baselines3 import TD3

    from sb3_plume.envs import PlumeTrackingEnv

    model = TD3("MlpPolicy", PlumeTrackingEnv(), policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    path = tmp_path_factory.mktemp("model") / "td3.zip"
    model.save(path)
    return str(path)


def test_sb3_model_and_navigator_share_the_protocol(td3_path):
    config = EvaluationConfig(workers=1, **dict(QUICK, episodes=2, max_seconds=60.0))
    model = evaluate(PolicySpec("td3", model_path=td3_path), config)
    nav = evaluate(PolicySpec("moth"), config)
    assert model.seeds == nav.seeds
    assert model.method == "td3" and len(model.trials) == 2
    # Learned policies get the paper's zigzag pre-search; a navigator runs its own find phase.
    assert all(t.presearch_seconds > 0 or t.first_detection_time is None for t in model.trials)
    assert all(t.presearch_seconds == 0 for t in nav.trials)
    repeat = evaluate(PolicySpec("td3", model_path=td3_path), config)
    assert numbers(model) == numbers(repeat)


def test_recurrent_predict_gets_state_and_episode_start():
    class Recorder:
        def __init__(self):
            self.calls = []

        def predict(self, obs, state=None, episode_start=None, deterministic=False):
            self.calls.append((state, bool(episode_start[0])))
            return np.zeros(1, dtype=np.float32), (len(self.calls),)

    recorder = Recorder()
    policy = ModelPolicy(recorder)
    assert policy.recurrent
    evaluate(policy, EvaluationConfig(**dict(QUICK, episodes=2, max_seconds=140.0)), method="recorder")
    starts = [i for i, (_, start) in enumerate(recorder.calls) if start]
    assert len(starts) == 2 and starts[0] == 0
    assert all(recorder.calls[i][0] is None for i in starts)          # state zeroed at each episode start
    assert recorder.calls[1][0] == (1,)                               # then threaded through


def test_a_model_trained_with_the_position_observation_gets_it_in_every_trial(tmp_path):
    from stable_baselines3 import TD3

    from sb3_plume.envs import PlumeTrackingEnv

    path = tmp_path / "td3_position.zip"
    from sb3_plume.envs.wrappers import ObservePosition

    model = TD3("MlpPolicy", ObservePosition(PlumeTrackingEnv()), policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    model.env_stack = {"env_wrapper": ["sb3_plume.envs.wrappers.ObservePosition"], "env_kwargs": {}}
    model.save(path)
    for workers in (1, 2):
        result = evaluate(PolicySpec("td3", model_path=str(path)),
                          EvaluationConfig(**dict(QUICK, episodes=2, max_seconds=60.0, workers=workers)))
        assert len(result.trials) == 2
    assert ModelPolicy(TD3.load(path)).env_wrapper == [{"sb3_plume.envs.wrappers.ObservePosition": {}}]


def test_a_model_of_an_earlier_version_maps_its_observation_keywords_and_one_without_a_record_fails_clearly(
        tmp_path):
    from stable_baselines3 import TD3

    from sb3_plume.envs import PlumeTrackingEnv
    from sb3_plume.envs.wrappers import ObservePosition

    path = tmp_path / "td3_old.zip"
    model = TD3("MlpPolicy", ObservePosition(PlumeTrackingEnv()), policy_kwargs={"net_arch": [8]}, seed=0, device="cpu")
    model.observation_env_kwargs = {"observe_position": True}  # what earlier versions saved
    model.save(path)
    assert ModelPolicy(TD3.load(path)).env_wrapper == [{"sb3_plume.envs.wrappers.ObservePosition": {}}]
    del model.observation_env_kwargs
    model.save(path)
    with pytest.raises(ValueError, match=r"observations of shape \(7,\), but its recorded wrapper stack \[\] gives "
                                         r"\(5,\)"):
        evaluate(PolicySpec("td3", model_path=str(path)),
                 EvaluationConfig(**dict(QUICK, episodes=1, max_seconds=30.0, workers=1)))


def test_json_schema(tmp_path):
    result = evaluate(PolicySpec("moth"), EvaluationConfig(workers=1, **dict(QUICK, episodes=2, max_seconds=30.0)))
    data = json.loads(json.dumps(result.to_dict()))
    for key in ("method", "success_rate", "mean_search_time", "std_search_time", "episodes", "zeta", "seed",
                "seeds", "trials"):
        assert key in data
    assert set(data["trials"][0]) >= {"seed", "success", "search_time", "trajectory", "outcome"}


@pytest.mark.parametrize("bad", [dict(zeta=-1.0), dict(start=(150.0, 0.0)), dict(source=(20.0, 60.0)),
                                 dict(episodes=0), dict(max_seconds=0.0)])
def test_bad_settings_are_rejected(bad):
    with pytest.raises(ValueError):
        EvaluationConfig(**bad).validate()


def test_a_trial_whose_plume_diverges_is_a_recorded_failure_not_a_crash(monkeypatch):
    """A NaN put in the wind field trips the simulator's real stability check: in trial 1 during the search,
    in trial 2 during the reset's warm-up. Both end as "diverged" failures; the other trials are untouched."""
    from sb3_plume.experiments import evaluation

    seeds = trial_seeds(QUICK["seed"], QUICK["episodes"])
    real_make_env = evaluation.make_env

    def make_env(config, policy):
        env = real_make_env(config, policy)
        sim, reset, step, trial = env.task.sim, env.reset, env.step, {}

        def corrupt_and_advance():
            sim.u[0, 10, 10] = np.nan
            sim.advance(1.0, [0])

        def env_reset(seed=None, options=None):
            trial.update(seed=seed, steps=0)
            return reset(seed=seed, options=options)

        def sim_reset(rngs, env_ids=None):
            type(sim).reset(sim, rngs, env_ids)
            if trial["seed"] == seeds[2]:
                corrupt_and_advance()

        def env_step(action):
            trial["steps"] += 1
            if trial["seed"] == seeds[1] and trial["steps"] == 5:
                sim.u[0, 10, 10] = np.nan
            return step(action)

        env.reset, env.step, sim.reset = env_reset, env_step, sim_reset
        return env

    config = EvaluationConfig(workers=1, **QUICK)
    clean = evaluate(PolicySpec("moth"), config)
    monkeypatch.setattr(evaluation, "make_env", make_env)
    result = evaluate(PolicySpec("moth"), config)
    assert [t.outcome for t in result.trials][1:3] == ["diverged", "diverged"]
    assert result.diverged == 2 and "2 diverged" in result.summary()
    during, at_reset = result.trials[1], result.trials[2]
    assert not during.success and during.search_time is None and during.end_time == pytest.approx(4.0)
    assert at_reset.end_time == 0.0 and at_reset.trajectory == [pytest.approx((80.0, -40.0))]
    assert at_reset.start == pytest.approx((80.0, -40.0))
    for index in (0, 3):
        assert numbers_of(result.trials[index]) == numbers_of(clean.trials[index])
    assert result.successes == sum(clean.trials[i].success for i in (0, 3))


def numbers_of(trial):
    return trial.outcome, trial.end_time, trial.trajectory
