"""Results over seeds (no Ray, no models): mean, std and bootstrap interval; ``tables --runs`` rows."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sb3_plume.experiments.aggregate import bootstrap_interval, seed_statistics
from sb3_plume.experiments.evaluation import EvaluationResult
from sb3_plume.experiments.tables import TableRun, runs_rows, seed_aggregates, tables_markdown, write_tables


def test_mean_std_and_interval_over_seeds() -> None:
    values = [0.80, 0.90, 0.85, 0.60, 0.95]
    stats = seed_statistics(values)
    assert stats.values == tuple(values)
    assert stats.mean == pytest.approx(0.82) and stats.std == pytest.approx(np.std(values))  # ddof 0
    assert min(values) <= stats.ci_low < stats.mean < stats.ci_high <= max(values)
    assert stats.confidence == 0.95
    assert seed_statistics(values) == stats  # seeded: a table regenerates the same interval
    # More seeds of the same spread: a narrower interval of the mean.
    low, high = bootstrap_interval(values * 8)
    assert high - low < stats.ci_high - stats.ci_low
    # A wider confidence level: a wider interval.
    low99, high99 = bootstrap_interval(values, confidence=0.99)
    assert low99 <= stats.ci_low and high99 >= stats.ci_high


def test_degenerate_seed_sets() -> None:
    assert seed_statistics([]) is None
    one = seed_statistics([120.0])
    assert (one.mean, one.std, one.ci_low, one.ci_high) == (120.0, 0.0, 120.0, 120.0)
    same = seed_statistics([0.5, 0.5, 0.5])
    assert same.std == 0.0 and same.ci_low == same.ci_high == 0.5
    with pytest.raises(ValueError, match="confidence"):
        bootstrap_interval([1.0, 2.0], confidence=1.5)


def result(successes: int, mean_time: float | None, episodes: int = 10) -> EvaluationResult:
    """A synthetic evaluation (only the summary fields the tables read)."""
    return EvaluationResult("rtd3", 5.0, 0, episodes, successes, successes / episodes, mean_time,
                            None if mean_time is None else 10.0, list(range(episodes)), (80.0, -40.0), (20.0, 0.0),
                            (1.0, 0.0), 400.0, 1, 0.0, [])


def test_table_row_over_seeds_with_interval_and_per_seed_rows(tmp_path: Path) -> None:
    seeds = [result(8, 100.0), result(6, 140.0), result(9, 120.0), result(0, None)]
    run = TableRun("rtd3", 5.0, None, label="Recurrent TD3, 4 seeds", seed_results=seeds,
                   seed_names=["seed 0", "seed 1", "seed 2", "seed 3"])
    aggregates = seed_aggregates(seeds)
    assert aggregates["success_rate"].mean == pytest.approx(0.575)
    assert aggregates["mean_search_time"].values == (100.0, 140.0, 120.0)  # a seed that never found it has no time
    text = tables_markdown([run], "sb3_plume tables --runs x")
    lines = text.splitlines()
    row = next(line for line in lines if line.startswith("| Recurrent TD3, 4 seeds"))
    assert "5.8 ± 3.5 /10 (8, 6, 9, 0), 95% CI " in row and "120.00 ± 16.33, 95% CI " in row
    assert "| ↳ seed 1 | 6/10 | 140.00 | 10.00 | — | — | — |" in lines
    assert "| ↳ seed 3 | 0/10 | — | — | — | — | — |" in lines
    write_tables([run], tmp_path / "t.md", tmp_path / "t.json", "cmd")
    entry = json.loads((tmp_path / "t.json").read_text())["runs"][0]
    assert [s["name"] for s in entry["seeds"]] == ["seed 0", "seed 1", "seed 2", "seed 3"]
    over = entry["over_seeds"]["success_rate"]
    assert over["mean"] == pytest.approx(0.575) and len(over["values"]) == 4
    assert over["ci_low"] < over["mean"] < over["ci_high"]
    # A row from --extra (no seed names) keeps today's form: no interval, no per-seed rows.
    plain = tables_markdown([TableRun("rtd3", 5.0, None, label="Two", seed_results=seeds[:2])], "c")
    assert "95% CI" not in plain and "↳" not in plain


def test_runs_rows_find_each_algorithm_and_its_last_stage(tmp_path: Path) -> None:
    for run, stages in {"rtd3_seed0": 4, "rtd3_seed1": 4, "rtd3_seed2": 3, "td3_seed5": 4, "notes": 1,
                        "rtd3_seed9": 0}.items():
        (tmp_path / run).mkdir()
        for k in range(1, stages + 1):
            (tmp_path / run / f"stage{k}").mkdir()
            (tmp_path / run / f"stage{k}" / "model.zip").write_bytes(b"")
    rows = runs_rows(tmp_path)
    assert [(r.label, r.method) for r in rows] == [("TD3, 1 seed", "td3"), ("Recurrent TD3, 3 seeds", "rtd3")]
    rtd3 = rows[1]
    assert rtd3.seed_names == ["seed 0", "seed 1", "seed 2 (stage 3)"]
    assert rtd3.models[2] == str(tmp_path / "rtd3_seed2" / "stage3" / "model.zip")
    with pytest.raises(FileNotFoundError, match="no trained runs"):
        runs_rows(tmp_path / "notes")


def test_paired_difference_counts_successes_and_its_interval_excludes_zero_only_for_a_real_gap():
    from sb3_plume.experiments.aggregate import paired_difference

    rng = np.random.default_rng(0)
    base = (rng.random(600) < 0.8).astype(int)
    better = base.copy()
    better[np.flatnonzero(base == 0)[:40]] = 1  # 40 more successes on the same trials
    diff, low, high = paired_difference(better, base)
    assert diff == 40 and 0 < low < 40 < high
    noisy = (rng.random(600) < 0.8).astype(int)  # another draw of the same agent: no real gap
    diff, low, high = paired_difference(noisy, base)
    assert low < 0 < high
    with pytest.raises(ValueError, match="equally long"):
        paired_difference([1, 0], [1])
