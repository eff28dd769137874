"""``sb3_plume export``: ship a trained run as a weights-only agent (policy.pt, manifest.json, README.md).

    sb3_plume export RUN NAME [--stage 4] [--evaluation results/tables.json] [--method METHOD] [--note TEXT] [--out DIR]

RUN is a ``sb3_plume train`` run folder (its ``run.json``; the model of ``--stage`` is exported) or a
``sb3_plume dagger`` folder (it holds ``dagger.json``; its ``model.zip`` is exported, as method ``dagger``). The
README names how the agent was trained (RL or imitation), the command, the stage summaries or DAgger rounds, and
its Table-protocol rows from ``--evaluation`` (a JSON of ``sb3_plume tables`` whose command names this model as
``--METHOD PATH``; an rtd3 run whose env runs a navigator, ``ResidualControl``, is method ``rtd3-residual`` unless
``--method`` says otherwise).
``--out`` defaults to ``sb3_plume/pretrained/NAME`` inside a source checkout (where shipped agents live) and to
``./NAME`` elsewhere. Load the result with ``sb3_plume.pretrained.load`` / ``--model DIR``: no pickles.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser("export", help="export a trained run as a weights-only agent with provenance",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a `sb3_plume train` or `sb3_plume dagger` run folder")
    parser.add_argument("name", help="the agent's name (folder name; pretrained:NAME once shipped)")
    parser.add_argument("--stage", type=int, default=4, help="curriculum stage to export (train runs)")
    parser.add_argument("--evaluation", type=Path, default=None, help="JSON written by `sb3_plume tables`")
    parser.add_argument("--method", default=None, metavar="METHOD",
                        help="the method the README's evaluation rows and Use line name: rtd3 or rtd3-residual for "
                             "an rtd3 run (default: rtd3-residual when its env has the ResidualControl wrapper, "
                             "else rtd3), the run's algorithm for others, dagger for a DAgger folder")
    parser.add_argument("--note", default="", help="a paragraph added to the README (provenance details)")
    parser.add_argument("--out", type=Path, default=None, help="export folder (default: see above)")
    parser.set_defaults(func=run)


def default_out(name: str) -> Path:
    shipped = Path("sb3_plume") / "pretrained"
    return shipped / name if (shipped / "__init__.py").is_file() else Path(name)


def export_methods(method: str) -> tuple[str, ...]:
    """The methods a run of ``method`` may be exported as: an RL-trained RecurrentTD3 model as ``rtd3`` or
    ``rtd3-residual`` (the same model class; the name says how it was trained), any other as its own."""
    return ("rtd3", "rtd3-residual") if method == "rtd3" else (method,)


def run(args: argparse.Namespace) -> int:
    from sb3_plume.envs import PLUME_TRACKING_ID
    from sb3_plume.envs.wrappers.stack import model_stack, wrapper_names
    from sb3_plume.experiments.policies import load_model
    from sb3_plume.experiments.provenance import curriculum_provenance, dagger_provenance, table_lines
    from sb3_plume.recurrent_td3 import export_policy

    if not args.run.is_dir():
        raise FileNotFoundError(f"run folder {str(args.run)!r} does not exist")
    meta = None
    if (args.run / "dagger.json").is_file():
        algo, method, model_path = "rtd3", "dagger", args.run / "model.zip"
    elif (args.run / "run.json").is_file():
        meta = json.loads((args.run / "run.json").read_text())
        algo = method = meta["settings"]["algo"]
        model_path = args.run / f"stage{args.stage}" / "model.zip"
    else:
        raise FileNotFoundError(f"{args.run} holds neither run.json (sb3_plume train) nor dagger.json "
                                "(sb3_plume dagger)")
    if not model_path.is_file():
        raise FileNotFoundError(f"model {str(model_path)!r} does not exist (--stage {args.stage}?)")
    if args.method is not None and args.method not in export_methods(method):
        raise ValueError(f"--method {args.method}: a {method} model exports as "
                         f"{' or '.join(export_methods(method))}")
    model = load_model(algo, str(model_path))  # a damaged model fails first, before the run's records are read
    stack = model_stack(model)
    if args.method is not None:
        method = args.method
    elif method == "rtd3" and stack is not None and "ResidualControl" in wrapper_names(stack["env_wrapper"]):
        method = "rtd3-residual"  # RL on top of the navigator that its env runs
    lines = (dagger_provenance(args.run, args.name) if meta is None
             else curriculum_provenance(args.run, args.name, args.stage, meta))
    evaluation = None
    if args.evaluation is not None:  # read and checked before anything is written
        evaluation = json.loads(args.evaluation.read_text())
        table = table_lines(evaluation, method, str(model_path))
    folder = export_policy(model, args.out or default_out(args.name), env_id=PLUME_TRACKING_ID)
    if evaluation is not None:
        lines += ["", *table]
    if args.note:
        lines += ["", args.note]
    if stack is not None and (stack["env_wrapper"] or stack["env_kwargs"]):  # recorded by the training commands
        lines += ["", f"Wrappers and env keywords: `{json.dumps(stack)}` (in `manifest.json`; `sb3_plume evaluate` "
                  "rebuilds them). Your own env needs the same: "
                  f"`apply_wrappers(gym.make('{PLUME_TRACKING_ID}', **{stack['env_kwargs']!r}), "
                  f"{stack['env_wrapper']!r})` with `sb3_plume.envs.wrappers.apply_wrappers`."]
    shipped = folder.resolve().parent == default_out(args.name).resolve().parent and folder.parent.name == "pretrained"
    if shipped:  # inside the package: the name users load it by
        lines += ["", f"Use: `sb3_plume evaluate --method {method} --model pretrained:{args.name} --zeta 5`, or "
                  f"`sb3_plume.pretrained.load({args.name!r})` for the policy.", ""]
    else:
        lines += ["", f"Use: `sb3_plume evaluate --method {method} --model {folder} --zeta 5`, or "
                  f"`sb3_plume.recurrent_td3.load_exported_policy({str(folder)!r})` for the policy.", ""]
    (folder / "README.md").write_text("\n".join(lines))
    print(f"wrote {folder}")
    return 0
