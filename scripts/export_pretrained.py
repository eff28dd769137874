"""Ship a trained run as a pretrained agent: weights-only export plus a README with its provenance.

    python scripts/export_pretrained.py runs/rtd3_g099_e1500 rtd3_plume --stage 4 \
        --evaluation results/tables.json

Writes ``sb3_plume/pretrained/NAME/{policy.pt,manifest.json,README.md}``. The README names the training
command (rebuilt from the run's run.json), the stage summaries, and the Table-protocol results of this
model from the ``--evaluation`` JSON written by ``sb3_plume tables``: its unlabelled rows of the model's method,
so that JSON's command must name this model (``--rtd3 RUN/stage4/model.zip``; checked). RUN may instead
be a folder of ``scripts/dagger_navigator.py`` (it holds ``dagger.json``; ``--stage`` does not apply):
its ``model.zip`` is exported and the README names the DAgger command, settings and rounds.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from summarise_runs import command_of  # noqa: E402

from sb3_plume.envs import PLUME_TRACKING_ID  # noqa: E402
from sb3_plume.experiments.policies import load_model  # noqa: E402
from sb3_plume.recurrent_td3 import export_policy  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def curriculum_provenance(run: Path, name: str, stage: int, meta: dict) -> list[str]:
    """README lines of a curriculum run: the command and the stage summaries."""
    lines = [f"# {name}", "", f"{meta['settings']['algo']} trained with this package's curriculum, "
             f"stage {stage} of `{run}` (weights-only export).", "", "Trained with:", "",
             f"    {command_of(meta['settings'])}", "", "| stage | zeta | episodes | train success (last 100) | eval "
             "success (Table protocol) |", "|---|---|---|---|---|"]
    for k in range(1, stage + 1):
        summary_path = run / f"stage{k}" / "summary.json"
        if not summary_path.exists():  # a run that started at a later stage (--init-from), e.g. a fine-tune
            continue
        s = json.loads(summary_path.read_text())
        final = s.get("final_eval") or {}
        rate, trials = final.get("success_rate"), final.get("episodes")
        evaluation = "—" if rate is None else f"{100 * rate:.0f}% of {trials}"
        last100 = f"{100 * s['success_rate_last100']:.0f}%"
        lines.append(f"| {k} | {s['zeta']:g} | {s['episodes']} | {last100} | {evaluation} |")
    return lines


def dagger_provenance(run: Path, name: str) -> list[str]:
    """README lines of a DAgger folder: the command, the env and the per-round log."""
    record = json.loads((run / "dagger.json").read_text())
    expert_kwargs = record.get("expert_kwargs") or {}
    arguments = f" with the arguments `{json.dumps(expert_kwargs)}`" if expert_kwargs else ""
    taught = "taught by DAgger from" if record["rounds"] else "continued by self-imitation, labelled by"
    lines = [f"# {name}", "", f"RecurrentTD3 actor {taught} the {record['method']} navigator{arguments} "
             f"(`{run}`, weights-only export; no RL: `sb3_plume.experiments.dagger`).", "", "Trained with:", "",
             f"    {record['command']}", "", f"Networks and task settings of `{record['config']}`; env keywords "
             f"`{json.dumps(record['env_kwargs'])}`; {record['wall_s'] / 60:.1f} min on one core.", "",
             "| round | expert acts with probability | episodes | rollouts at the source |", "|---|---|---|---|"]
    for entry in record["rounds"]:
        lines.append(f"| {entry['round']} | {entry['expert_probability']:.3g} | {entry['episodes']} | "
                     f"{100 * entry['success']:.0f}% |")
    if record.get("polish"):  # dagger_navigator.py --polish-steps: a final low-rate fit on the whole dataset
        polish = record["polish"]
        lines += ["", f"Then {polish['steps']} fitting steps at learning rate {polish['learning_rate']:g} on all "
                  f"{polish['dataset_episodes']} episodes of the DAgger dataset (final loss {polish['loss']:.4f})."]
    if record.get("self_rounds"):  # then self-imitation (sb3_plume.experiments.self_imitation)
        lines += ["", f"Then self-imitation, settings `{json.dumps(record['self_imitation'])}`:", "",
                  "| round | seeds | deterministic runs at the source | seeds a noisy run improved |",
                  "|---|---|---|---|"]
        lines += [f"| {e['round']} | {e['episodes']} | {100 * e['success']:.0f}% | {100 * e['improved']:.0f}% |"
                  for e in record["self_rounds"]]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a `sb3_plume train` run folder, or a scripts/dagger_navigator.py one")
    parser.add_argument("name")
    parser.add_argument("--stage", type=int, default=4)
    parser.add_argument("--evaluation", type=Path, help="JSON written by `sb3_plume tables`")
    parser.add_argument("--note", default="", help="a paragraph added to the README (provenance details)")
    args = parser.parse_args()
    if (args.run / "dagger.json").exists():
        algo, model_path, lines = "rtd3", args.run / "model.zip", dagger_provenance(args.run, args.name)
    else:
        meta = json.loads((args.run / "run.json").read_text())
        algo, model_path = meta["settings"]["algo"], args.run / f"stage{args.stage}" / "model.zip"
        lines = curriculum_provenance(args.run, args.name, args.stage, meta)
    model = load_model(algo, str(model_path))  # the class of the run's algorithm (rtd3, rdpg, td3)
    folder = export_policy(model, ROOT / "sb3_plume" / "pretrained" / args.name, env_id=PLUME_TRACKING_ID)
    if args.evaluation and args.evaluation.exists():
        data = json.loads(args.evaluation.read_text())
        if f"--{algo} {model_path}" not in data["command"]:
            raise SystemExit(f"{args.evaluation}: its command does not evaluate {model_path} as --{algo} "
                             f"(command: {data['command']})")
        lines += ["", f"Table protocol (`{data['command']}`):", "", "| zeta | success | mean time (s) | std (s) |",
                  "|---|---|---|---|"]
        for run in data["runs"]:
            # The method's own rows (extra rows carry a label, and several seeds no single result).
            if run.get("method") == algo and not run.get("skipped") and not run.get("label"):
                mean, std = run.get("mean_search_time"), run.get("std_search_time")
                lines.append(f"| {run['zeta']:g} | {run['successes']}/{run['episodes']} | "
                             f"{'—' if mean is None else f'{mean:.1f}'} | {'—' if std is None else f'{std:.1f}'} |")
    if args.note:
        lines += ["", args.note]
    observation = getattr(model, "observation_env_kwargs", None)
    if observation:  # recorded by the training scripts; the manifest carries it
        lines += ["", f"Observation: env keywords `{json.dumps(observation)}` (in `manifest.json`; `sb3_plume "
                  "evaluate` and the scripts apply them). Your own env needs the same: "
                  f"`gym.make('{PLUME_TRACKING_ID}', **{observation!r})`."]
    lines += ["", f"Use: `sb3_plume evaluate --method {algo} --model pretrained:" + args.name + " --zeta 5`, or",
              f"`sb3_plume.pretrained.load({args.name!r})` for the policy.", ""]
    (folder / "README.md").write_text("\n".join(lines))
    print(f"wrote {folder}")


if __name__ == "__main__":
    main()
