"""Summarise `sb3_plume train` run folders into results/training_runs.md (and a JSON copy of the stages).

    python research/scripts/summarise_runs.py runs/rtd3_e1500 runs/td3_e1500 ... [--out results/training_runs.md]
        [--curves results/training_curves]

For each run: the command that made it (rebuilt from its run.json), then one row per finished stage with
the training success rate (all episodes and the last 100, exploration noise on) and the final evaluation
on the Table protocol (deterministic policy, start (80, -40), 400 s). Each run's training curve (every episode's
success, stage by stage) goes to ``--curves``/RUN.json, which ``sb3_plume plot curves`` reads in place of the run
folder, so that a figure can be drawn again after ``runs/`` is gone.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sb3_plume.experiments.provenance import train_command


def pct(value: float | None) -> str:
    return "—" if value is None else f"{100 * value:.0f}%"


def write_curve(run: Path, command: str, folder: Path) -> None:
    """``folder``/RUN.json: the command and, per finished stage, its zeta and every episode's success as 0/1."""
    from sb3_plume.experiments.plotting import CURVE_FORMAT, stage_successes

    stages = []
    for k, successes in enumerate(stage_successes(run), start=1):
        summary = run / f"stage{k}" / "summary.json"
        if not summary.is_file():
            break
        stages.append({"stage": k, "zeta": json.loads(summary.read_text())["zeta"],
                       "success": "".join("1" if success else "0" for success in successes)})
    folder.mkdir(parents=True, exist_ok=True)
    record = {"format": CURVE_FORMAT, "run": run.name, "command": command, "stages": stages}
    (folder / f"{run.name}.json").write_text(json.dumps(record, indent=1) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=Path("results/training_runs.md"))
    parser.add_argument("--append", action="store_true",
                        help="keep the runs already in --out (those not named again) and add these after them")
    parser.add_argument("--curves", type=Path, default=Path("results/training_curves"),
                        help="folder for one training-curve file per run (RUN.json)")
    args = parser.parse_args()
    kept, stages_json, commands = [], {}, []
    if args.append and args.out.is_file():
        old = args.out.read_text()
        commands = [line for line in old.splitlines() if line.startswith("Written by `")]
        names = {run.name for run in args.runs}
        for section in old.split("\n## ")[1:]:
            if section.split("\n", 1)[0].strip() not in names:
                kept.append("## " + section.rstrip() + "\n")
        if args.out.with_suffix(".json").is_file():
            stages_json = {k: v for k, v in json.loads(args.out.with_suffix(".json").read_text()).items()
                           if k.split("/")[0] not in names}
    commands.append("Written by `python research/scripts/summarise_runs.py " + " ".join(map(str, args.runs))
                    + (" --append" if args.append else "") + "`.")
    lines = ["# Training runs", "", *commands, "", "Training success uses the exploration noise; the evaluation is "
             "deterministic, on the Table protocol (start (80, -40), source (20, 0), 400 s) at the stage's zeta.", "",
             *kept]
    for run in args.runs:
        meta = json.loads((run / "run.json").read_text())
        hp = meta["hyperparams"]
        lines += [f"## {run.name}", "", f"`{train_command(meta['settings'])}`", ""]
        if meta.get("note"):
            lines += [meta["note"], ""]
        if meta["settings"]["stage"] != "all":
            stages = ", ".join(p.parent.name[len("stage"):] for p in sorted(run.glob("stage*/summary.json")))
            lines += [f"Run one stage per call (`--stage` {stages} in turn, same other arguments); run.json keeps "
                      "the last call.", ""]
        lines += [
                  f"gamma = {hp.get('gamma')}, batch = {hp.get('batch_size')}, lr = {hp.get('learning_rate')}, "
                  f"policy_kwargs = {hp.get('policy_kwargs')}", "",
                  "| stage | zeta | episodes | episode limit (s) | train success (all / last 100) | eval success "
                  "| eval trials | wall (s) |",
                  "|---|---|---|---|---|---|---|---|"]
        for summary_path in sorted(run.glob("stage*/summary.json")):
            s = json.loads(summary_path.read_text())
            stages_json[f"{run.name}/{summary_path.parent.name}"] = s
            final = s.get("final_eval") or {}
            limit = (s.get("env_kwargs") or hp.get("env_kwargs") or {}).get("max_episode_seconds", "—")
            lines.append(f"| {s['stage']} | {s['zeta']:g} | {s['episodes']} | {limit} | {pct(s['success_rate'])} / "
                         f"{pct(s['success_rate_last100'])} | {pct(final.get('success_rate'))} | "
                         f"{final.get('episodes', '—')} | {s['wall_seconds']:.0f} |")
        lines.append("")
        write_curve(run, train_command(meta["settings"]), args.curves)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines))
    args.out.with_suffix(".json").write_text(json.dumps(stages_json, indent=2))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
