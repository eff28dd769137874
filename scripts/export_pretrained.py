"""Ship a trained run as a pretrained agent: weights-only export plus a README with its provenance.

    python scripts/export_pretrained.py runs/rtd3_g099_e1500 rtd3_plume --stage 4 \
        --evaluation results/tables.json

Writes ``sb3_plume/pretrained/NAME/{policy.pt,manifest.json,README.md}``. The README names the training
command (rebuilt from the run's run.json), the stage summaries, and the Table-protocol results of this
model found in the ``--evaluation`` JSON written by ``sb3_plume tables`` (entries whose model path is the
run's stage model).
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("name")
    parser.add_argument("--stage", type=int, default=4)
    parser.add_argument("--evaluation", type=Path, help="JSON written by `sb3_plume tables`")
    parser.add_argument("--note", default="", help="a paragraph added to the README (provenance details)")
    args = parser.parse_args()
    model_path = args.run / f"stage{args.stage}" / "model.zip"
    meta = json.loads((args.run / "run.json").read_text())
    algo = meta["settings"]["algo"]
    model = load_model(algo, str(model_path))  # the class of the run's algorithm (rtd3, rdpg, td3)
    folder = export_policy(model, ROOT / "sb3_plume" / "pretrained" / args.name, env_id=PLUME_TRACKING_ID)
    lines = [f"# {args.name}", "", f"{meta['settings']['algo']} trained with this package's curriculum, "
             f"stage {args.stage} of `{args.run}` (weights-only export).", "", "Trained with:", "",
             f"    {command_of(meta['settings'])}", "", "| stage | zeta | episodes | train success (last 100) | eval "
             "success (Table protocol) |", "|---|---|---|---|---|"]
    for k in range(1, args.stage + 1):
        s = json.loads((args.run / f"stage{k}" / "summary.json").read_text())
        final = s.get("final_eval") or {}
        rate, trials = final.get("success_rate"), final.get("episodes")
        evaluation = "—" if rate is None else f"{100 * rate:.0f}% of {trials}"
        last100 = f"{100 * s['success_rate_last100']:.0f}%"
        lines.append(f"| {k} | {s['zeta']:g} | {s['episodes']} | {last100} | {evaluation} |")
    if args.evaluation and args.evaluation.exists():
        data = json.loads(args.evaluation.read_text())
        lines += ["", f"Table protocol (`{data['command']}`):", "", "| zeta | success | mean time (s) | std (s) |",
                  "|---|---|---|---|"]
        for run in data["runs"]:
            # The method's own rows (extra rows carry a label, and several seeds no single result).
            if run.get("method") == meta["settings"]["algo"] and not run.get("skipped") and not run.get("label"):
                mean, std = run.get("mean_search_time"), run.get("std_search_time")
                lines.append(f"| {run['zeta']:g} | {run['successes']}/{run['episodes']} | "
                             f"{'—' if mean is None else f'{mean:.1f}'} | {'—' if std is None else f'{std:.1f}'} |")
    if args.note:
        lines += ["", args.note]
    lines += ["", f"Use: `sb3_plume evaluate --method {algo} --model pretrained:" + args.name + " --zeta 5`, or",
              f"`sb3_plume.pretrained.load({args.name!r})` for the policy.", ""]
    (folder / "README.md").write_text("\n".join(lines))
    print(f"wrote {folder}")


if __name__ == "__main__":
    main()
