"""The paper's Tables I-II (zeta = 2 and 5, start (80, -40), 400 s, 100 trials), regenerated.

Every method goes through the one evaluation protocol of :mod:`sb3_plume.experiments.evaluation`; the
learned methods need a model (a saved ``.zip`` or a weights-only export). The output puts our numbers
next to the paper's.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_plume.experiments.evaluation import EvaluationConfig, EvaluationResult, evaluate
from sb3_plume.experiments.policies import MODEL_METHODS, PolicySpec

#: Tables I (zeta = 2) and II (zeta = 5) of the paper: successes out of 100, mean and std search time (s).
PAPER_TABLES: dict[float, dict[str, tuple[int, float, float]]] = {
    2.0: {"moth": (100, 133.16, 50.54), "bayesian": (100, 147.25, 30.80), "td3": (77, 117.62, 49.02),
          "rdpg": (90, 131.32, 89.96), "rtd3": (100, 101.05, 36.04)},
    5.0: {"moth": (59, 287.37, 112.22), "bayesian": (88, 190.02, 91.87), "td3": (60, 167.25, 88.26),
          "rdpg": (68, 202.02, 134.72), "rtd3": (92, 141.74, 85.10)},
}
TABLE_METHODS = ("moth", "bayesian", "td3", "rdpg", "rtd3")
METHOD_NAMES = {"moth": "Moth-inspired", "bayesian": "Bayesian inference", "td3": "TD3", "rdpg": "RDPG",
                "rtd3": "Recurrent TD3", "surge-cast": "Surge-cast", "infotaxis": "Infotaxis",
                "zigzag": "Zigzag", "ppo_lstm": "PPO-LSTM"}


@dataclass
class TableRun:
    """One cell of the tables: a method at one zeta, or why it was skipped."""

    method: str
    zeta: float
    result: EvaluationResult | None
    skipped: str | None = None


def regenerate_tables(
    models: dict[str, str], methods: tuple[str, ...] = TABLE_METHODS, zetas: tuple[float, ...] = (2.0, 5.0),
    episodes: int = 100, seed: int = 0, workers: int | None = None, progress: bool = True,
) -> list[TableRun]:
    """Evaluate ``methods`` at each of ``zetas`` under the Table protocol.

    :param models: model path per learned method (``{"rtd3": "runs/rtd3/stage4/model.zip"}``); learned
        methods without one are skipped, with the reason recorded
    """
    runs = []
    for zeta in zetas:
        for method in methods:
            if method in MODEL_METHODS and method not in models:
                runs.append(TableRun(method, zeta, None, skipped="no model given"))
                continue
            spec = PolicySpec(method, model_path=models.get(method))
            config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=seed, workers=workers, progress=progress,
                                      keep_trajectories=False)
            runs.append(TableRun(method, zeta, evaluate(spec, config, method=method)))
    return runs


def _cell(result: EvaluationResult | None, skipped: str | None) -> tuple[str, str, str]:
    if result is None:
        return (f"— ({skipped})", "—", "—")
    mean = "—" if result.mean_search_time is None else f"{result.mean_search_time:.2f}"
    std = "—" if result.std_search_time is None else f"{result.std_search_time:.2f}"
    return (f"{result.successes}/{result.episodes}", mean, std)


def tables_markdown(runs: list[TableRun], command: str) -> str:
    """Markdown with one table per zeta: ours and the paper's, row by row."""
    lines = ["# Tables I-II, regenerated", "", f"Command: `{command}`", "",
             "Protocol: start (80, -40) m, source (20, 0) m, U0 = (1, 0) m/s, 400 s per trial. Mean and std "
             "of the search time are over successful trials; the search time includes the zigzag pre-search.",
             ""]
    for zeta in sorted({r.zeta for r in runs}):
        title = "Table I (laminar)" if zeta == 2.0 else "Table II (turbulent)" if zeta == 5.0 else "Table"
        lines += [f"## {title}, zeta = {zeta:g}", "", "| method | success | mean time (s) | std (s) | paper: success |"
                  " paper: mean | paper: std |", "|---|---|---|---|---|---|---|"]
        for run in (r for r in runs if r.zeta == zeta):
            ours = _cell(run.result, run.skipped)
            paper = PAPER_TABLES.get(zeta, {}).get(run.method)
            theirs = ("—", "—", "—") if paper is None else (f"{paper[0]}/100", f"{paper[1]:.2f}", f"{paper[2]:.2f}")
            lines.append(f"| {METHOD_NAMES.get(run.method, run.method)} | " + " | ".join(ours + theirs) + " |")
        lines.append("")
    return "\n".join(lines)


def write_tables(runs: list[TableRun], markdown_path: Path, json_path: Path | None, command: str) -> None:
    markdown_path.parent.mkdir(parents=True, exist_ok=True)
    markdown_path.write_text(tables_markdown(runs, command))
    if json_path is not None:
        data: list[dict[str, Any]] = []
        for run in runs:
            entry: dict[str, Any] = {"method": run.method, "zeta": run.zeta, "skipped": run.skipped}
            if run.result is not None:
                summary = run.result.to_dict()
                summary.pop("trials")
                entry.update(summary)
            data.append(entry)
        json_path.write_text(json.dumps({"command": command, "runs": data}, indent=2))
