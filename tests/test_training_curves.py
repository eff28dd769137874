"""Training curves (Fig. 5): a committed curve file draws the same curve as the run folder it was written from."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from sb3_plume.experiments.plotting import load_curve, plot_training_curves

ROOT = Path(__file__).resolve().parents[1]


def summarise_runs():
    spec = importlib.util.spec_from_file_location("summarise_runs", ROOT / "research" / "scripts" / "summarise_runs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def fake_run(folder: Path, stages: list[list[bool]]) -> Path:
    for k, successes in enumerate(stages, start=1):
        stage = folder / f"stage{k}"
        stage.mkdir(parents=True)
        episodes = [{"success": bool(s), "time": 1.0} for s in successes]
        (stage / "episodes.json").write_text(json.dumps({"episodes": episodes}))
        (stage / "summary.json").write_text(json.dumps({"stage": k, "zeta": 1.0 + k}))
    return folder


def test_a_curve_file_gives_the_run_folders_curve(tmp_path):
    rng = np.random.default_rng(0)
    stages = [list(rng.random(n) < p) for n, p in ((150, 0.3), (220, 0.6), (180, 0.9))]
    run = fake_run(tmp_path / "runs" / "demo_seed0", stages)
    summarise_runs().write_curve(run, "sb3_plume train --seed 0", tmp_path / "curves")
    curve_file = tmp_path / "curves" / "demo_seed0.json"
    record = json.loads(curve_file.read_text())
    assert record["run"] == "demo_seed0" and record["command"] == "sb3_plume train --seed 0"
    assert [s["zeta"] for s in record["stages"]] == [2.0, 3.0, 4.0]
    from_folder, from_file = load_curve(run, window=50), load_curve(curve_file, window=50)
    np.testing.assert_array_equal(from_folder[0], from_file[0])
    np.testing.assert_allclose(from_folder[1], from_file[1])
    assert from_file[2] == [150, 370, 550]
    # The rolling mean at the last episode is the success rate of the last 50.
    assert from_file[1][-1] == pytest.approx(np.mean(stages[2][-50:]))
    out = tmp_path / "fig.png"
    plot_training_curves({"demo": [curve_file], "same, from the folder": [run]}, out, window=50)
    assert out.stat().st_size > 1000


def test_a_file_that_is_not_a_curve_is_refused(tmp_path):
    bad = tmp_path / "other.json"
    bad.write_text(json.dumps({"stages": []}))
    with pytest.raises(ValueError, match="not a training-curve file"):
        load_curve(bad)
    with pytest.raises(FileNotFoundError, match="no finished stage"):
        load_curve(tmp_path)
