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
    env = make_env(config, policy.zigzag_presearch)
    n = config.episodes
    cols = min(columns, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 4.2 * rows), squeeze=False)
    records = []
    for k, seed in enumerate(trial_seeds(config.seed, n)):
        record = run_trial(env, policy, config, k, seed)
        records.append(record)
        ax = axes[k // cols][k % cols]
        filaments, _ = env.task.sim.filaments(0)
        ax.scatter(filaments[:, 0], filaments[:, 1], s=1, c="0.6", alpha=0.5, lw=0)
        path = np.asarray(record.trajectory)
        pre = int(round(record.presearch_seconds / env.task.task.step_seconds))
        ax.plot(path[: pre + 1, 0], path[: pre + 1, 1], "--", color="tab:blue", lw=1.0)
        ax.plot(path[pre:, 0], path[pre:, 1], color="tab:blue", lw=1.2)
        ax.plot(*record.start, "s", color="tab:green", ms=6)
        ax.plot(*record.source, "*", color="tab:red", ms=13)
        style_area_axes(ax, env.task.plume_config)
        ax.set_title(f"{spec.method}, zeta={config.zeta:g}: {record.outcome} at {record.end_time:.0f} s", fontsize=9)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return records
