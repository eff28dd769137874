"""``downwind_start_probability``: random starts drawn downwind of the source, as the paper's Table start is."""

import math

import numpy as np
import pytest

from sb3_plume.envs import PlumeTrackingEnv, PlumeTrackingVecEnv
from sb3_plume.envs.config import DOWNWIND_START_HALF_ANGLE

KWARGS = {"zigzag_presearch": False}
RANDOM_SOURCE = {"random_source": True}


def start_angles(env: PlumeTrackingEnv, seeds: range) -> tuple[np.ndarray, np.ndarray]:
    """Per reset: the start's angle (rad) off the episode's mean wind seen from the source, and its distance (m)."""
    angles, distances = [], []
    for seed in seeds:
        _, info = env.reset(seed=seed)
        offset = np.asarray(info["position"]) - np.asarray(info["source"])
        wind = env.unwrapped.task.sim.mean_wind[0]
        cosine = offset @ wind / (np.linalg.norm(offset) * np.linalg.norm(wind))
        angles.append(math.acos(np.clip(cosine, -1.0, 1.0)))
        distances.append(np.linalg.norm(offset))
    return np.array(angles), np.array(distances)


def test_every_start_is_downwind_of_its_source_also_with_the_wind_turned():
    episodes = {"downwind_start_probability": 1.0, "wind_angle_range": (-20, 20), **RANDOM_SOURCE}
    env = PlumeTrackingEnv(zeta=2.0, episodes=episodes, **KWARGS)
    angles, distances = start_angles(env, range(60))
    assert np.all(angles <= DOWNWIND_START_HALF_ANGLE + 1e-9)
    assert np.all(distances >= env.unwrapped.task_config.episodes.min_start_distance)
    # The sources are drawn anew with their starts and still spread over the area.
    sources = np.array([env.reset(seed=s)[1]["source"] for s in range(60)])
    assert np.ptp(sources[:, 1]) > 40.0


def test_uniform_starts_are_downwind_far_less_often_and_the_probability_mixes_them():
    uniform, _ = start_angles(PlumeTrackingEnv(zeta=2.0, episodes=RANDOM_SOURCE, **KWARGS), range(200))
    half = {"downwind_start_probability": 0.5, **RANDOM_SOURCE}
    mixed, _ = start_angles(PlumeTrackingEnv(zeta=2.0, episodes=half, **KWARGS), range(200))
    in_cone = DOWNWIND_START_HALF_ANGLE + 1e-9
    assert np.mean(uniform <= in_cone) < 0.3
    # Half the resets downwind, the other half uniform (a quarter of those in the cone by chance at most).
    assert 0.45 < np.mean(mixed <= in_cone) < 0.75


def test_a_fixed_source_keeps_its_place_and_the_batched_env_draws_the_same_starts():
    env = PlumeTrackingEnv(zeta=2.0, source=(30.0, 10.0), zigzag_presearch=False,
                           episodes={"downwind_start_probability": 1.0})
    angles, _ = start_angles(env, range(20))
    assert np.all(angles <= DOWNWIND_START_HALF_ANGLE + 1e-9)
    assert env.reset(seed=3)[1]["source"] == pytest.approx((30.0, 10.0))
    kwargs = {"episodes": {"downwind_start_probability": 1.0, **RANDOM_SOURCE}, **KWARGS}
    single = PlumeTrackingEnv(zeta=2.0, **kwargs)
    batched = PlumeTrackingVecEnv(n_envs=2, zeta=2.0, **kwargs)
    batched.seed(11)
    batched.reset()
    _, info = single.reset(seed=11)
    assert batched.reset_infos[0]["position"] == pytest.approx(info["position"])
    assert batched.reset_infos[0]["source"] == pytest.approx(info["source"])


def test_a_source_with_no_room_downwind_and_a_bad_probability_are_clear_errors():
    env = PlumeTrackingEnv(zeta=2.0, source=(94.0, 0.0), zigzag_presearch=False,
                           episodes={"downwind_start_probability": 1.0})
    with pytest.raises(ValueError, match=r"no start downwind of the source \(94.0, 0.0\)"):
        env.reset(seed=0)
    for bad in (-0.1, 1.5, float("nan")):
        with pytest.raises(ValueError, match=r"downwind_start_probability=.* must be in \[0, 1\]"):
            PlumeTrackingEnv(zeta=2.0, episodes={"downwind_start_probability": bad})


def test_the_evaluation_draws_downwind_starts_and_their_sources_from_the_trial_seed():
    from sb3_plume.experiments.evaluation import EvaluationConfig, evaluate
    from sb3_plume.experiments.policies import PolicySpec

    config = EvaluationConfig(episodes=6, start=None, source=None, downwind_start=True, max_seconds=20, seed=5,
                              workers=1, progress=False, keep_trajectories=False)
    spec = PolicySpec("surge-cast")
    first, again = evaluate(spec, config), evaluate(spec, config)
    for trial in first.trials:
        offset = np.subtract(trial.start, trial.source)
        assert math.acos(offset[0] / np.linalg.norm(offset)) <= DOWNWIND_START_HALF_ANGLE + 1e-9  # wind along +x
    assert len({trial.source for trial in first.trials}) == 6
    assert [(t.start, t.source) for t in again.trials] == [(t.start, t.source) for t in first.trials]
    with pytest.raises(ValueError, match=r"downwind_start=True draws the start: it needs start=None"):
        EvaluationConfig(start=(80.0, -40.0), downwind_start=True).validate()


def test_join_refuses_validations_with_different_start_rules():
    from sb3_plume.experiments.validation import join_validations

    def run(first_trial, downwind):
        return {"protocol": {"zetas": [2.0], "wind_angles": [0.0], "episodes": 2, "seed": 20000, "source": None,
                             "first_trial": first_trial, "downwind_starts": downwind},
                "models": [{"model": "M", "cells": {"zeta = 2": {"successes": 1, "episodes": 2,
                                                                 "mean_search_time": 90.0, "diverged": 0,
                                                                 "outcomes": [1, 0]}}}]}
    with pytest.raises(ValueError, match="different start rules: downwind_starts False and True"):
        join_validations(run(0, False), run(2, True))
    assert join_validations(run(0, True), run(2, True))["protocol"]["downwind_starts"] is True


def test_validate_downwind_starts_says_so_in_its_record_and_report(tmp_path):
    import json

    from sb3_plume.cli.main import main

    out = tmp_path / "downwind.md"
    assert main(["validate", '{"wall_margin": 6}', "--method", "surge-cast", "--zetas", "2", "--episodes", "2",
                 "--downwind-starts", "--workers", "1", "--out", str(out)]) == 0
    assert json.loads(out.with_suffix(".json").read_text())["protocol"]["downwind_starts"] is True
    assert "Random start downwind of the source (within 45 deg of the mean wind)" in out.read_text()
