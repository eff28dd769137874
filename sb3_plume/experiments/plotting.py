"""Trajectory figures like the paper's Figs. 6-7: robot paths over the plume at the end of each trial.

matplotlib (Agg) is imported only here, when a figure is asked for.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from sb3_plume.envs.rendering import style_area_axes
from sb3_plume.experiments.evaluation import EvaluationConfig, make_env, run_trial, trial_seeds
from sb3_plume.experiments.policies import PolicySpec


def plot_trajectories(spec: PolicySpec, config: EvaluationConfig, out: str | Path, columns: int = 2) -> list:
    """Run ``config.episodes`` trials in this process, draw one panel per trial into the PNG ``out``.

    Each panel shows the filaments at the trial's end (grey), the path (blue; pre-search dashed), the start
    (square) and the source (red star). Returns the trial records.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    config.validate()
    policy = spec.build()
    env = make_env(config, policy)
    n = config.episodes
    cols = min(columns, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.2 * rows), squeeze=False)
    records = []
    for k, seed in enumerate(trial_seeds(config.seed, n)):
        record = run_trial(env, policy, config, k, seed)
        records.append(record)
        ax = axes[k // cols][k % cols]
        filaments, _ = env.unwrapped.task.sim.filaments(0)
        ax.scatter(filaments[:, 0], filaments[:, 1], s=1, c="0.6", alpha=0.5, lw=0)
        path = np.asarray(record.trajectory)
        pre = int(round(record.presearch_seconds / env.unwrapped.task_config.robot.step_seconds))
        ax.plot(path[: pre + 1, 0], path[: pre + 1, 1], "--", color="tab:blue", lw=1.0)
        ax.plot(path[pre:, 0], path[pre:, 1], color="tab:blue", lw=1.2)
        ax.plot(*record.start, "s", color="tab:green", ms=6)
        ax.plot(*record.source, "*", color="tab:red", ms=13)
        style_area_axes(ax, env.unwrapped.plume_config)
        ax.set_title(f"{spec.method}, zeta={config.zeta:g}: {record.outcome} at {record.end_time:.0f} s", fontsize=9)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return records


#: ``format`` of a training-curve file (``research/scripts/summarise_runs.py --curves``): per stage, one 0/1 per
#: episode.
CURVE_FORMAT = "sb3_plume-training-curve-1"


def stage_successes(run: str | Path) -> list[list[float]]:
    """Every episode's training success (0 or 1), stage by stage, of a run folder or a training-curve file."""
    import json

    run = Path(run)
    if run.is_file():
        record = json.loads(run.read_text())
        if record.get("format") != CURVE_FORMAT:
            raise ValueError(f"{str(run)!r} is not a training-curve file (format {CURVE_FORMAT!r})")
        return [[float(c == "1") for c in stage["success"]] for stage in record["stages"]]
    stages = []
    for k in range(1, 5):
        path = run / f"stage{k}" / "episodes.json"
        if not path.is_file():
            break
        stages.append([float(e["success"]) for e in json.loads(path.read_text())["episodes"]])
    return stages


def load_curve(run: str | Path, window: int = 100) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """(episode index, rolling ``window``-episode training success, stage boundaries) of a run.

    ``run``: a run folder (its ``stageK/episodes.json``, finished stages in order) or a training-curve file
    (``results/training_curves/RUN.json``); episodes are counted over the stages.
    """
    successes: list[float] = []
    boundaries: list[int] = []
    for stage in stage_successes(run):
        successes += stage
        boundaries.append(len(successes))
    if not successes:
        raise FileNotFoundError(f"{str(run)!r} holds no finished stage (stageK/episodes.json or a curve file)")
    values = np.asarray(successes)
    kernel = np.ones(min(window, values.size)) / min(window, values.size)
    rolling = np.convolve(values, kernel, mode="valid")
    return np.arange(values.size - rolling.size + 1, values.size + 1), rolling, boundaries


def plot_training_curves(groups: dict[str, list[str | Path]], out: str | Path, window: int = 100) -> None:
    """Training success over the curriculum like the paper's Fig. 5: one colour per label, one line per run.

    :param groups: label -> run folders (several seeds of one method share a label and colour)
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4))
    boundaries: list[int] = []
    for colour, (label, runs) in zip(plt.rcParams["axes.prop_cycle"].by_key()["color"], groups.items(), strict=False):
        for k, run in enumerate(runs):
            x, y, bounds = load_curve(run, window)
            ax.plot(x, 100 * y, color=colour, lw=1.2, alpha=0.85, label=label if k == 0 else None)
            boundaries = bounds if len(bounds) > len(boundaries) else boundaries
    for b in boundaries[:-1]:
        ax.axvline(b, color="0.7", lw=0.8, ls=":")
    ax.set_xlabel("training episode (all stages)")
    ax.set_ylabel(f"training success, last {window} episodes (%)")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
