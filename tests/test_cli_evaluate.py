"""``sb3_plume evaluate`` and ``sb3_plume plot`` through a subprocess, as a user runs them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest


def run_cli(*args: str, cwd=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sb3_plume", *args], capture_output=True, text=True, timeout=120,
                          cwd=cwd)


def test_evaluate_writes_json(tmp_path):
    """The moth navigator (hand-coded, on the float64 simulator) on trials 0-1 of trial seed 3: both found, in
    128 and 145 s of 1-s steps; cut to 60 s, neither (the source is 72 m from the start)."""
    from sb3_plume.experiments.evaluation import trial_seeds

    found = {}
    for max_steps in ("400", "60"):
        out = tmp_path / f"moth_{max_steps}.json"
        proc = run_cli("evaluate", "--method", "moth", "--zeta", "2", "--episodes", "2", "--max-steps", max_steps,
                       "--seed", "3", "--workers", "1", "--no-progress", "--json", str(out))
        assert proc.returncode == 0, proc.stderr
        data = found[max_steps] = json.loads(out.read_text())
        assert data["method"] == "moth" and data["episodes"] == 2 and data["zeta"] == 2.0 and data["seed"] == 3
        assert [t["seed"] for t in data["trials"]] == data["seeds"] == trial_seeds(3, 2)
    assert found["400"]["successes"] == 2 and [t["search_time"] for t in found["400"]["trials"]] == [128.0, 145.0]
    assert found["60"]["successes"] == 0 and [(t["outcome"], t["end_time"]) for t in found["60"]["trials"]] == [
        ("timeout", 60.0), ("timeout", 60.0)]


@pytest.mark.parametrize("args", [
    ["--method", "teleport"],
    ["--method", "ppo_lstm"],  # no shipped agent: names --model
    ["--method", "td3", "--model", "does/not/exist.zip"],
    ["--method", "moth", "--zeta", "-1"],
    ["--method", "moth", "--start", "150", "0"],
    ["--method", "moth", "--source", "20", "-70"],
    ["--method", "moth", "--episodes", "0"],
    ["--method", "surge-cast", "--navigator-kwargs", '{"wall": 3}'],  # unknown argument
    ["--method", "surge-cast", "--navigator-kwargs", '{"wall_margin": 90}'],  # out of range
    ["--method", "surge-cast", "--navigator-kwargs", "[1"],  # not JSON
    ["--method", "rtd3", "--navigator-kwargs", "{}"],  # not a hand-coded method
])
def test_bad_input_one_line_no_traceback(args):
    proc = run_cli("evaluate", *args, "--no-progress")
    assert proc.returncode != 0
    assert "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr


def test_navigator_kwargs_reach_the_navigator(tmp_path):
    # Casts that turn back 6 m before a crosswind wall keep the robot inside where the spec's navigator leaves
    # (trial seeds 0-4 from a start beside the crosswind wall y = -50, the source upwind along it).
    outcomes = {}
    for name, extra in (("spec", []), ("walls", ["--navigator-kwargs", '{"wall_margin": 6}'])):
        out = tmp_path / f"{name}.json"
        proc = run_cli("evaluate", "--method", "surge-cast", "--zeta", "5", "--start", "60", "-45", "--source", "10",
                       "-40", "--episodes", "5", "--seed", "3", "--workers", "1", "--no-progress", "--no-trajectories",
                       "--json", str(out), *extra)
        assert proc.returncode == 0, proc.stderr
        outcomes[name] = [t["outcome"] for t in json.loads(out.read_text())["trials"]]
    assert "left_area" not in outcomes["walls"]
    assert outcomes["walls"] != outcomes["spec"]


def test_evaluate_without_model_uses_the_shipped_agent(tmp_path):
    out = tmp_path / "rtd3.json"
    proc = run_cli("evaluate", "--method", "rtd3", "--episodes", "1", "--max-steps", "30", "--workers", "1",
                   "--no-progress", "--json", str(out))
    assert proc.returncode == 0, proc.stderr
    assert "using the shipped agent pretrained:rtd3_wind_frame_plume" in proc.stderr  # the end-to-end RL agent
    assert json.loads(out.read_text())["episodes"] == 1


@pytest.mark.parametrize(("method", "agent"), [("rtd3", "rtd3_wind_frame_plume"),
                                               ("rtd3-residual", "rtd3_residual_plume"),
                                               ("dagger", "rtd3_dagger_plume")])
def test_each_learned_method_resolves_to_its_own_shipped_agent(method, agent):
    """``--method rtd3`` is the paper's method, end-to-end RL; ``--method rtd3-residual`` the RL correction of
    surge-cast; a model named with ``--model`` is used as given, whichever of the two names loads it."""
    from sb3_plume.cli.evaluate import protocol_from_args
    from sb3_plume.cli.main import build_parser

    spec, _ = protocol_from_args(build_parser().parse_args(["evaluate", "--method", method]))
    assert (spec.method, spec.model_path) == (method, f"pretrained:{agent}")
    other = "pretrained:rtd3_residual_plume" if method == "rtd3" else "pretrained:rtd3_plume"
    spec, _ = protocol_from_args(build_parser().parse_args(["evaluate", "--method", method, "--model", other]))
    assert (spec.method, spec.model_path) == (method, other)


def test_plot_trajectories(tmp_path):
    out = tmp_path / "traj.png"
    proc = run_cli("plot", "trajectories", "--method", "moth", "--zeta", "2", "--seed", "0", "--max-steps", "60",
                   "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
