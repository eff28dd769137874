"""scripts/tune_navigator.py and scripts/dagger_navigator.py as a user runs them: results written, bad input refused."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def run_script(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "scripts" / name), *args], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)


def test_tune_navigator_keeps_the_better_setting_and_writes_every_one_tried(tmp_path):
    out = tmp_path / "tuning.md"
    # The defaults first, then each listed value; the best by the stated rule (successes, then mean time).
    proc = run_script("tune_navigator.py", "--method", "surge-cast", "--param", "wall_margin", "6", "--zetas", "5",
                      "--episodes", "6", "--workers", "1", "--source", "10", "-40", "--seed", "3", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(out.with_suffix(".json").read_text())
    assert [entry["setting"] for entry in data["tried"]] == [{}, {"wall_margin": 6.0}]
    best = max(data["tried"], key=lambda e: (e["successes"], -e["mean_time"]))
    assert data["best"] == best["setting"]
    assert "| defaults |" in out.read_text() and "| wall_margin=6 |" in out.read_text()


@pytest.mark.parametrize(("script", "args", "message"), [
    ("tune_navigator.py", ["--param", "lost_time", "abc"], "'abc' is not a number"),
    ("tune_navigator.py", ["--param", "wall_margin", "90"], "wall_margin=90.0 m must be None or lie in"),
    ("tune_navigator.py", ["--param", "lost_time", "2", "--start", "foo"], "must be NAME=VALUE"),
    ("dagger_navigator.py", ["--expert-kwargs", '{"wall": 3}'], "unexpected keyword argument 'wall'"),
    ("dagger_navigator.py", ["--max-episode-seconds", "0"], "--max-episode-seconds 0.0: must be a positive"),
    ("dagger_navigator.py", ["--max-episode-seconds", "nan"], "--max-episode-seconds nan: must be a positive"),
    ("dagger_navigator.py", ["--exit-weight", "-2"], "--exit-weight -2.0: must be a positive weight"),
    ("dagger_navigator.py", ["--exit-weight", "5", "--exit-window", "0"], "--exit-window 0: must be a number of"),
])
def test_bad_input_is_one_line_naming_the_value(tmp_path, script, args, message):
    proc = run_script(script, *args, "--out", str(tmp_path / "out.md" if script.startswith("tune") else tmp_path))
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr and message in proc.stderr, proc.stderr


def test_dagger_max_episode_seconds_sets_the_rollouts_time_limit(tmp_path):
    proc = run_script("dagger_navigator.py", "--out", str(tmp_path), "--iterations", "0", "--episodes", "1",
                      "--steps", "1", "--batch-size", "1", "--max-episode-seconds", "12", "--seed", "3")
    assert proc.returncode == 0, proc.stderr
    record = json.loads((tmp_path / "dagger.json").read_text())
    assert record["env_kwargs"]["max_episode_seconds"] == 12.0
    assert record["exit_weight"] is None
    assert "--max-episode-seconds 12" in record["command"]


def test_exit_reweight_weights_the_approach_of_rollouts_that_left_the_area_only():
    import numpy as np

    from sb3_plume.imitation.dagger import RelabelledEpisode, exit_reweight
    from sb3_plume.simulator import PlumeConfig

    reweight = exit_reweight(PlumeConfig(), 10.0, 3)  # area x in [0, 100], y in [-50, 50] m

    def episode(position, success=False):
        return RelabelledEpisode(np.zeros((6, 7), np.float32), np.zeros((5, 1), np.float32),
                                 np.zeros((5, 1), np.float32), success, None, {"position": np.array(position)})

    out = reweight(episode((-0.4, 20.0)))
    np.testing.assert_array_equal(out.weights, [1, 1, 10, 10, 10])
    assert reweight(episode((50.0, 50.7))).weights is not None  # through the top wall
    for kept in (episode((30.0, 2.0)), episode((0.0, -50.0)), episode((101.0, 0.0), success=True)):
        assert reweight(kept) is kept  # a timeout inside, a corner on the wall, a success


def test_trial_outcomes_counts_exits_by_wall_and_the_time_after_first_detection(tmp_path):
    found = {"success": True, "outcome": "found", "first_detection_time": 2.0, "search_time": 5.0,
             "source": [10.0, 0.0], "trajectory": [[16.0, 8.0], [15.0, 8.0], [13.0, 4.0], [12, 2], [11, 1], [10, 0]]}
    lost = {"success": False, "outcome": "left_area", "first_detection_time": 1.0, "search_time": None,
            "source": [10.0, 0.0], "trajectory": [[1.0, 0.0], [-0.5, 0.0]]}
    never = {"success": False, "outcome": "timeout", "first_detection_time": None, "search_time": None,
             "source": [10.0, 0.0], "trajectory": [[50.0, 0.0]]}
    path = tmp_path / "result.json"
    path.write_text(json.dumps({"successes": 1, "episodes": 3, "trials": [found, lost, never]}))
    proc = run_script("trial_outcomes.py", str(path))
    assert proc.returncode == 0, proc.stderr
    assert "outcomes: {'found': 1, 'left_area': 1, 'timeout': 1}" in proc.stdout
    assert "never detected: 1" in proc.stdout and "exits by wall: {'x = 0': 1}" in proc.stdout
    assert "[2.0, 5.0, 3.0]" in proc.stdout  # detected at (13, 4): 5 m from the source, 3 s before reaching it
    assert "timeouts: mean closest approach, distance at the end (m): [40.0, 40.0]" in proc.stdout
    by_the_source = {**never, "first_detection_time": 1.0, "trajectory": [[20.0, 0.0], [12.0, 0.0], [18.0, 0.0]]}
    path.write_text(json.dumps({"successes": 0, "episodes": 2, "trials": [never, by_the_source]}))
    proc = run_script("trial_outcomes.py", str(path))
    assert "timeouts: mean closest approach, distance at the end (m): [21.0, 24.0]" in proc.stdout  # (40+2, 40+8)/2
    proc = run_script("trial_outcomes.py", str(path), "--failures")
    assert ("timeout, detected 1 s: closest 2.0 m at (12, 0) after 1 s, then x down to 12; ended at (18, 0)"
            in proc.stdout)  # passed the source by 2 m and went back downwind
    assert "timeout, detected never: closest 40.0 m at (50, 0) after 0 s" in proc.stdout
    path.write_text(json.dumps({"successes": 1, "episodes": 3, "trials": [found, lost, never]}))
    proc = run_script("trial_outcomes.py", str(path), "--positions-at", "1", "4")
    assert proc.returncode == 0, proc.stderr
    # At 1 s: (15, 8), (-0.5, 0) and (50, 0), the last two where they ended; distances 9.4, 10.5 and 40.
    assert "1 s: mean x, y, distance to source (m): [21.5, 2.7, 20.0]" in proc.stdout
    assert "4 s: mean x, y, distance to source (m): [20.2, 0.3, 17.3]" in proc.stdout
    proc = run_script("trial_outcomes.py", str(path), "--positions-at", "-3")
    assert proc.returncode != 0 and "Traceback" not in proc.stderr and "--positions-at [-3.0]" in proc.stderr
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps({"successes": 0, "episodes": 1, "trials": [{**never, "trajectory": None}]}))
    proc = run_script("trial_outcomes.py", str(bare))
    assert proc.returncode != 0 and "Traceback" not in proc.stderr and "no trajectories" in proc.stderr


def test_the_observation_settings_travel_with_the_model_into_exports_and_evaluation(tmp_path):
    """A student trained on a log-scaled delta is evaluated on a log-scaled delta, from its .zip and its export."""
    from sb3_plume.experiments.evaluation import EvaluationConfig, make_env
    from sb3_plume.experiments.policies import ModelPolicy, load_model
    from sb3_plume.recurrent_td3 import export_policy

    config = ROOT / "zoo_configs" / "rtd3_dagger.yml"
    proc = run_script("dagger_navigator.py", "--out", str(tmp_path), "--config", str(config), "--iterations", "0",
                      "--episodes", "1", "--steps", "1", "--batch-size", "1", "--seed", "3")
    assert proc.returncode == 0, proc.stderr
    wrappers = [{"sb3_plume.envs.wrappers.ObservePosition": {}},
                {"sb3_plume.envs.wrappers.LogDelta": {"delta_max": 400}}]
    model = load_model("rtd3", str(tmp_path / "model.zip"))
    assert model.env_stack == {"env_wrapper": wrappers, "env_kwargs": {}}
    folder = export_policy(model, tmp_path / "export", env_id="sb3_plume/PlumeTracking-v0")
    assert json.loads((folder / "manifest.json").read_text())["env_wrapper"] == wrappers
    for loaded in (model, load_model("rtd3", str(folder))):
        policy = ModelPolicy(loaded)
        assert policy.env_wrapper == wrappers
        env = make_env(EvaluationConfig(zeta=2.0, episodes=1, workers=1, progress=False), policy)
        assert type(env).__name__ == "LogDelta" and env.delta_max == 400.0
    # --init refuses a config whose observation differs from the model's.
    proc = run_script("dagger_navigator.py", "--out", str(tmp_path / "again"), "--init", str(tmp_path / "model.zip"),
                      "--iterations", "0", "--episodes", "1", "--steps", "1", "--batch-size", "1")
    assert proc.returncode != 0 and "Traceback" not in proc.stderr
    assert "was trained with" in proc.stderr, proc.stderr


def test_imitation_error_splits_the_students_error_by_the_teachers_state():
    proc = run_script("imitation_error.py", "pretrained:rtd3_dagger_plume", "--expert-kwargs",
                      '{"wall_margin": 6, "lost_time": 3, "max_casts": 1}', "--episodes", "3", "--zeta", "5")
    assert proc.returncode == 0, proc.stderr
    rows = [line for line in proc.stdout.splitlines() if line.startswith("| ") and "steps" not in line]
    states = {row.split(" | ")[0][2:] for row in rows}
    assert states <= {"surging (odour within lost_time)", "cast leg 1", "zigzag after the last cast"}, states
    shares = [float(row.rstrip(" |").split(" | ")[-1]) for row in rows]
    assert sum(shares) == pytest.approx(1.0, abs=0.03)  # the shares split the whole error
    proc = run_script("imitation_error.py", "pretrained:rtd3_dagger_plume", "--expert-kwargs", '{"walls": 1}')
    assert proc.returncode != 0 and "Traceback" not in proc.stderr and "walls" in proc.stderr


def test_trial_outcomes_versus_cross_tabulates_the_same_trials(tmp_path):
    def trial(seed, outcome, detected_at=None):
        return {"seed": seed, "success": outcome == "found", "outcome": outcome, "first_detection_time": detected_at,
                "search_time": None, "source": [10.0, 0.0], "trajectory": [[50.0, 0.0]]}

    a, b, other = tmp_path / "a.json", tmp_path / "b.json", tmp_path / "other.json"
    a.write_text(json.dumps({"successes": 1, "episodes": 3, "trials": [
        trial(1, "found"), trial(2, "left_area", 30.0), trial(3, "left_area")]}))
    b.write_text(json.dumps({"successes": 3, "episodes": 3, "trials": [
        trial(1, "found"), trial(2, "found"), trial(3, "found")]}))
    other.write_text(json.dumps({"successes": 0, "episodes": 1, "trials": [trial(9, "timeout")]}))
    proc = run_script("trial_outcomes.py", str(a), "--versus", str(b))
    assert proc.returncode == 0, proc.stderr
    # Trials, then those in which the first agent never detected odour (trial 2 did, at 30 s).
    assert "left_area | found | 2 | 1" in proc.stdout and "found | found | 1 | 1" in proc.stdout
    proc = run_script("trial_outcomes.py", str(a), "--versus", str(other))
    assert proc.returncode != 0 and "Traceback" not in proc.stderr and "different trials" in proc.stderr
