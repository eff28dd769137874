"""Where a result comes from: the machine that measured it, and the README text of a shipped agent (the command that
trained it, how each stage or round went, its Table results).

Read by ``sb3_plume export`` and ``sb3_plume tables``; the curriculum's command is rebuilt from a run's ``run.json``,
DAgger's is the one ``sb3_plume dagger`` recorded in ``dagger.json`` with every option spelled out.
"""

from __future__ import annotations

import json
import shlex
from pathlib import Path
from typing import Any


def cpu_name() -> str:
    """The CPU's model name and its native bf16 support, e.g. ``"AMD EPYC (avx512_bf16)"``: trajectories depend on a
    CPU's fp32 kernels, so a trial's outcome is reproduced exactly only on the CPU that recorded it."""
    model, flags = "unknown CPU", set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
            elif line.startswith("flags"):
                flags = set(line.split(":", 1)[1].split())
    except OSError:
        pass
    native = [flag for flag in ("amx_bf16", "avx512_bf16") if flag in flags]
    return f"{model} ({', '.join(native) or 'no native bf16'})"

def train_command(settings: dict[str, Any]) -> str:
    """The ``sb3_plume train`` command of a run's recorded settings (``run.json``'s ``settings``)."""
    parts = ["sb3_plume train", f"--algo {settings['algo']}", f"--stage {settings['stage']}"]
    if settings.get("config"):
        parts.append(f"--config {settings['config']}")
    episodes = settings["episodes"]
    episodes = ",".join(map(str, episodes)) if isinstance(episodes, list | tuple) else episodes
    parts += [f"--episodes {episodes}", f"--output {settings['output']}", f"--seed {settings['seed']}",
              f"--checkpoint-every {settings['checkpoint_every']}", f"--eval-every {settings['eval_every']}",
              f"--eval-episodes {settings['eval_episodes']}"]
    if settings.get("snapshot_every"):
        parts.append(f"--snapshot-every {settings['snapshot_every']}")
    if settings.get("warmup_fraction", 0.1) != 0.1:
        parts.append(f"--warmup-fraction {settings['warmup_fraction']}")
    if settings.get("init_from"):
        parts.append(f"--init-from {settings['init_from']}")
    parts += [f"--env-kwarg {shlex.quote(f'{k}={v}')}" for k, v in (settings.get("env_overrides") or {}).items()]
    return " ".join(parts)


def curriculum_provenance(run: Path, name: str, stage: int, meta: dict[str, Any]) -> list[str]:
    """README lines of a curriculum run: how it was trained (RL), the command and the stage summaries."""
    algo = meta["settings"]["algo"]
    lines = [f"# {name}", "", f"{algo} trained by RL with this package's curriculum, stage {stage} of `{run}` "
             "(weights-only export).", "", "Trained with:", "", f"    {train_command(meta['settings'])}", "",
             "| stage | zeta | episodes | train success (last 100) | eval success (Table protocol) |",
             "|---|---|---|---|---|"]
    for k in range(1, stage + 1):
        summary_path = run / f"stage{k}" / "summary.json"
        if not summary_path.exists():  # a run that started at a later stage (--init-from), e.g. a fine-tune
            continue
        summary = json.loads(summary_path.read_text())
        final = summary.get("final_eval") or {}
        rate, trials = final.get("success_rate"), final.get("episodes")
        evaluation = "—" if rate is None else f"{100 * rate:.0f}% of {trials}"
        lines.append(f"| {k} | {summary['zeta']:g} | {summary['episodes']} | "
                     f"{100 * summary['success_rate_last100']:.0f}% | {evaluation} |")
    return lines


def dagger_provenance(run: Path, name: str) -> list[str]:
    """README lines of a DAgger folder: imitation (no RL), the command, the env and the per-round log."""
    record = json.loads((run / "dagger.json").read_text())
    expert_kwargs = record.get("expert_kwargs") or {}
    arguments = f" with the arguments `{json.dumps(expert_kwargs)}`" if expert_kwargs else ""
    lines = [f"# {name}", "", f"RecurrentTD3's LSTM actor taught by DAgger from the {record['method']} "
             f"navigator{arguments} (`{run}`, weights-only export). Imitation, no RL: it copies its teacher "
             "(`sb3_plume.imitation.dagger`).", "", "Trained with:", "", f"    {record['command']}", "",
             f"Networks and task settings of `{record['config']}`; env keywords `{json.dumps(record['env_kwargs'])}`; "
             f"{record['wall_s'] / 60:.1f} min on one core.", "",
             "| round | expert acts with probability | episodes | rollouts at the source |", "|---|---|---|---|"]
    for entry in record["rounds"]:
        lines.append(f"| {entry['round']} | {entry['expert_probability']:.3g} | {entry['episodes']} | "
                     f"{100 * entry['success']:.0f}% |")
    return lines


def table_lines(evaluation: dict[str, Any], method: str, model_path: str) -> list[str]:
    """The Table-protocol rows of ``model_path`` from a ``sb3_plume tables`` JSON whose command evaluated it as
    ``--METHOD PATH`` (``ValueError`` otherwise)."""
    if f"--{method} {model_path}" not in evaluation["command"]:
        raise ValueError(f"the tables JSON's command does not evaluate {model_path} as --{method} "
                         f"(command: {evaluation['command']})")
    from sb3_plume.experiments.evaluation import WindCondition

    recorded = evaluation.get("condition") or {}  # files written before the tables had a wind option: the Table's
    condition = WindCondition(tuple(recorded.get("mean_wind") or (1.0, 0.0)), recorded.get("wind_turn"))
    protocol = "Table protocol" if condition.is_table else f"Table start and source in a {condition.describe()}"
    lines = [f"{protocol} (`{evaluation['command']}`):", "", "| zeta | success | mean time (s) | std (s) |",
             "|---|---|---|---|"]
    for run in evaluation["runs"]:
        # The method's own rows (extra rows carry a label, and several seeds no single result).
        if run.get("method") == method and not run.get("skipped") and not run.get("label"):
            mean, std = run.get("mean_search_time"), run.get("std_search_time")
            lines.append(f"| {run['zeta']:g} | {run['successes']}/{run['episodes']} | "
                         f"{'—' if mean is None else f'{mean:.1f}'} | {'—' if std is None else f'{std:.1f}'} |")
    return lines
