"""``sb3_plume tables``: regenerate the paper's Tables I-II with every method through one protocol."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from sb3_plume.experiments.evaluation import TABLE_MEAN_WIND

#: Learned methods that take a model (``--rtd3 PATH``, ``--rtd3-residual PATH`` ...); each defaults to its shipped
#: agent (:data:`sb3_plume.pretrained.DEFAULT_AGENTS`).
LEARNED = ("rtd3", "rtd3-residual", "dagger", "td3", "rdpg")
#: The rows of ``sb3_plume tables`` with no arguments, one per method: the paper's five methods in its order, then
#: the two strongest hand-coded ones, the RL residual on surge-cast, the imitation agent and (added with it) its
#: teacher, so that neither RL on top of a navigator nor imitation is read as the paper's end-to-end RL.
DEFAULT_METHODS = ("moth", "bayesian", "td3", "rdpg", "rtd3", "surge-cast", "infotaxis", "rtd3-residual", "dagger")
#: Label of the teacher's row that follows the ``dagger`` row.
TEACHER_LABEL = "Surge-cast as tuned for teaching (the DAgger agent's teacher)"


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "tables", help="regenerate Tables I-II (zeta = 2 and 5) for baselines and trained models",
        description=__doc__.splitlines()[0],
    )
    from sb3_plume import pretrained

    for method in LEARNED:
        shipped = pretrained.DEFAULT_AGENTS.get(method)
        parser.add_argument(f"--{method}", metavar="PATH", dest=option_dest(method),
                            help=f"saved {method} model (.zip, export folder or pretrained:NAME; default: "
                                 + (f"pretrained:{shipped})" if shipped else "none)"))
    parser.add_argument("--methods", nargs="*", default=list(DEFAULT_METHODS),
                        help="methods to include, one row each (default: the paper's five, surge-cast, infotaxis, "
                             "the RL residual on surge-cast, the DAgger agent and its teacher; none: only --extra "
                             "and --runs rows)")
    parser.add_argument("--extra", action="append", default=[], metavar="LABEL=METHOD:PATH[,PATH...]",
                        help="an extra row: a method with one model, or several (seeds: mean ± std over them); "
                             "for a hand-coded method LABEL=METHOD:{JSON arguments}, e.g. "
                             "'Walls=surge-cast:{\"wall_margin\": 6}'")
    parser.add_argument("--runs", action="append", default=[], metavar="DIR",
                        help="a row per algorithm of the <algo>_seed<S> runs in DIR (e.g. a sweep's --output): "
                             "mean ± std and 95%% bootstrap interval over seeds, then one row per seed")
    parser.add_argument("--zetas", nargs="+", type=float, default=[2.0, 5.0], help="turbulence values")
    parser.add_argument("--episodes", type=int, default=100, help="trials per method and zeta (paper: 100)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the trials (1: the published Tables')")
    parser.add_argument("--mean-wind", type=float, nargs=2, default=TABLE_MEAN_WIND, metavar=("UX", "UY"),
                        help="mean wind U0 in m/s of every row's trials (default: the Table's 1 0); another one "
                             "leaves the paper's columns out")
    parser.add_argument("--wind-turn", type=float, nargs=2, default=None, metavar=("SECONDS", "DEGREES"),
                        help="turn the mean wind by DEGREES (counter-clockwise) at SECONDS of every trial of every "
                             "row (default: a steady wind, the Table's); leaves the paper's columns out")
    parser.add_argument("--workers", type=int, default=None, help="worker processes (default: one per core)")
    parser.add_argument("--keep", metavar="JSON", action="append", default=[],
                        help="keep the rows of an earlier tables JSON (same --seed, --episodes, --mean-wind and "
                             "--wind-turn) that this run does not evaluate, marked with the command that did (their "
                             "models need not exist here); repeatable")
    parser.add_argument("--notes", metavar="FILE", default=None,
                        help="Markdown paragraphs to print under the command (e.g. what each row is)")
    parser.add_argument("--out", default="results/tables.md", help="markdown output")
    parser.add_argument("--json", default="results/tables.json", help="JSON output")
    parser.set_defaults(func=run)


def option_dest(method: str) -> str:
    """The argparse destination of ``--METHOD PATH`` (``rtd3-residual`` -> ``rtd3_residual``)."""
    return method.replace("-", "_")


def method_models(args: argparse.Namespace) -> dict[str, str]:
    """The model of each learned method among ``args.methods``: its ``--METHOD PATH``, else its shipped agent (a
    method with neither is left out, and its row says so)."""
    from sb3_plume import pretrained

    models = {m: getattr(args, option_dest(m)) for m in LEARNED if getattr(args, option_dest(m), None)}
    for method in LEARNED:  # learned methods without --PATH use their shipped agent, if any
        shipped = pretrained.default_for(method)
        if method in args.methods and method not in models and shipped:
            models[method] = shipped
    return models


def extra_rows(args: argparse.Namespace) -> list:
    """The rows after the methods' own (:class:`~sb3_plume.experiments.tables.ExtraRow`): the DAgger agent's teacher
    when ``dagger`` is among the methods, then ``--extra`` and ``--runs``, in their order."""
    from sb3_plume.experiments.tables import ExtraRow, runs_rows

    extras = [ExtraRow.parse(text) for text in args.extra] + [row for folder in args.runs for row in runs_rows(folder)]
    if "dagger" in args.methods:  # an imitation row is shown beside the navigator it copies
        from sb3_plume.cli.dagger import SHIPPED_TEACHER_KWARGS

        extras.insert(0, ExtraRow(TEACHER_LABEL, "surge-cast", [SHIPPED_TEACHER_KWARGS]))
    return extras


def run(args: argparse.Namespace) -> int:
    from sb3_plume.cli.evaluate import wind_condition
    from sb3_plume.experiments.evaluation import EvaluationConfig
    from sb3_plume.experiments.policies import MODEL_METHODS, PolicySpec
    from sb3_plume.experiments.tables import (
        check_kept_protocol,
        evaluate_extra_rows,
        keep_rows,
        load_table_runs,
        regenerate_tables,
        tables_markdown,
        write_tables,
    )

    # Check the wind, read the kept rows and the notes first: a bad value or file fails before any trial runs.
    try:
        condition = wind_condition(args.mean_wind, args.wind_turn, calm=False, zetas=tuple(args.zetas))
        for zeta in args.zetas:  # each zeta's protocol: the turbulence, trials and workers
            try:
                EvaluationConfig(episodes=args.episodes, zeta=zeta, seed=args.seed, workers=args.workers,
                                 **condition.settings()).validate()
            except ValueError as exc:
                raise ValueError(f"zeta {zeta:g}: {exc}") from exc
        kept = [run for path in args.keep for run in load_table_runs(path)]
        notes = Path(args.notes).read_text() if args.notes else None
        check_kept_protocol(kept, tuple(args.zetas), args.episodes, args.seed, condition)
    except (ValueError, OSError) as exc:
        raise SystemExit(f"sb3_plume tables: {exc}") from None
    models = method_models(args)
    extras = extra_rows(args)
    for row in extras:
        for path in row.models:
            PolicySpec(row.method, model_path=path).check()
    # Fail before hours of trials: method known, model file present and loadable.
    for method in args.methods:
        if method not in MODEL_METHODS or method in models:
            PolicySpec(method, model_path=models.get(method)).check()
    runs = regenerate_tables(models, tuple(args.methods), tuple(args.zetas), args.episodes, args.seed, args.workers,
                             condition=condition)
    if extras:
        extra_runs = evaluate_extra_rows(extras, tuple(args.zetas), args.episodes, args.seed, args.workers,
                                         condition=condition)
        # Each zeta's extra rows follow that zeta's method rows.
        runs = [r for z in args.zetas for r in [*(r for r in runs if r.zeta == z),
                                                 *(r for r in extra_runs if r.zeta == z)]]
    if kept:
        runs = keep_rows(runs, kept, tuple(args.zetas), args.episodes, args.seed, condition)
    command = "sb3_plume " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    write_tables(runs, Path(args.out), Path(args.json) if args.json else None, command, notes, condition)
    print(tables_markdown(runs, command, notes, condition))
    return 0
