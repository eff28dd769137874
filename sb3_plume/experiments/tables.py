"""The paper's Tables I-II (zeta = 2 and 5, start (80, -40), 400 s, 100 trials), regenerated.

Every method goes through the one evaluation protocol of :mod:`sb3_plume.experiments.evaluation`; the
learned methods need a model (a saved ``.zip`` or a weights-only export). The output puts our numbers
next to the paper's. The same trials can run in another wind (a :class:`WindCondition`: another mean wind, or one
that turns during each trial); the output then names that wind and leaves the paper's numbers out.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from sb3_plume import pretrained
from sb3_plume.experiments.aggregate import SeedStatistics, seed_statistics
from sb3_plume.experiments.evaluation import (
    TABLE_WIND,
    EvaluationConfig,
    EvaluationResult,
    TrialRecord,
    WindCondition,
    evaluate,
)
from sb3_plume.experiments.policies import MODEL_METHODS, NAVIGATOR_METHODS, PolicySpec, navigator_arguments

#: Tables I (zeta = 2) and II (zeta = 5) of the paper: successes out of 100, mean and std search time (s).
PAPER_TABLES: dict[float, dict[str, tuple[int, float, float]]] = {
    2.0: {"moth": (100, 133.16, 50.54), "bayesian": (100, 147.25, 30.80), "td3": (77, 117.62, 49.02),
          "rdpg": (90, 131.32, 89.96), "rtd3": (100, 101.05, 36.04)},
    5.0: {"moth": (59, 287.37, 112.22), "bayesian": (88, 190.02, 91.87), "td3": (60, 167.25, 88.26),
          "rdpg": (68, 202.02, 134.72), "rtd3": (92, 141.74, 85.10)},
}
TABLE_METHODS = ("moth", "bayesian", "td3", "rdpg", "rtd3")
#: Row labels. They say how an agent was trained: ``rtd3`` is the paper's method (end-to-end RL), ``rtd3-residual``
#: RL on top of a hand-coded navigator, and ``dagger`` imitates one and is never labelled as an RL result.
METHOD_NAMES = {"moth": "Moth-inspired", "bayesian": "Bayesian inference", "td3": "TD3", "rdpg": "RDPG",
                "rtd3": "Recurrent TD3",
                "rtd3-residual": "Recurrent TD3, RL residual on surge-cast (the DAgger agent's teacher)",
                "dagger": "LSTM actor, DAgger from surge-cast (no RL)",
                "surge-cast": "Surge-cast", "infotaxis": "Infotaxis", "zigzag": "Zigzag", "ppo_lstm": "PPO-LSTM"}


@dataclass
class TableRun:
    """One cell of the tables: a method at one zeta, or why it was skipped.

    ``label`` names an extra row (e.g. "Recurrent TD3 (paper settings)"); ``seed_results`` holds one
    result per trained seed when the row aggregates several models of one method. ``seed_names`` (rows
    from ``--runs``) adds a bootstrap interval to the row and one row per seed under it. ``models`` holds the
    :func:`model_identity` behind each result (``seed_results``' in order, else ``result``'s; None: a navigator
    with its recorded parameters).
    """

    method: str
    zeta: float
    result: EvaluationResult | None
    skipped: str | None = None
    label: str | None = None
    seed_results: list[EvaluationResult] | None = None
    seed_names: list[str] | None = None
    kept_from: str | None = None
    models: list[dict[str, Any] | None] | None = None

    @property
    def row_name(self) -> str:
        return self.label or METHOD_NAMES.get(self.method, self.method)


def model_identity(method: str, model: str | None) -> dict[str, Any] | None:
    """What a row evaluated: a model's path or ``pretrained:NAME`` with the sha256 of its weights file (an export's
    ``policy.pt``, a saved model's ``.zip``), or a navigator's JSON arguments; None for a navigator as recorded."""
    if model is None:
        return None
    if method in NAVIGATOR_METHODS:
        return {"navigator_kwargs": json.loads(model)}
    from sb3_plume.recurrent_td3.export import WEIGHTS_FILE

    path = Path(pretrained.resolve(model))
    weights = path / WEIGHTS_FILE if path.is_dir() else path if path.exists() else Path(f"{path}.zip")
    return {"model": model, "weights_sha256": hashlib.sha256(weights.read_bytes()).hexdigest()}


def trial_columns(result: EvaluationResult) -> dict[str, list[Any]]:
    """The trials of ``result`` in trial order, compactly: outcome, search time (None on failure), end time (s)."""
    return {"outcome": [t.outcome for t in result.trials], "search_time": [t.search_time for t in result.trials],
            "end_time": [t.end_time for t in result.trials]}


def _summary_trials(summary: dict[str, Any]) -> list[TrialRecord]:
    """The trials of a tables JSON summary (none in files written before they were kept). The file holds each
    trial's outcome and times: its pre-search time is NaN here and its first detection unknown (None)."""
    columns = summary.get("trials") or {"outcome": [], "search_time": [], "end_time": []}
    start, source = tuple(summary["start"]), tuple(summary["source"])
    return [TrialRecord(index=k, seed=int(seed), success=outcome == "found", outcome=outcome, search_time=search,
                        end_time=float(end), presearch_seconds=math.nan, first_detection_time=None, start=start,
                        source=source)
            for k, (seed, outcome, search, end) in enumerate(zip(summary["seeds"], columns["outcome"],
                                                                 columns["search_time"], columns["end_time"],
                                                                 strict=False))]


def _summary_result(summary: dict[str, Any]) -> EvaluationResult:
    """An EvaluationResult from a tables JSON summary."""
    def pair(value):
        return None if value is None else tuple(value)

    return EvaluationResult(
        method=summary["method"], zeta=float(summary["zeta"]), seed=int(summary["seed"]),
        episodes=int(summary["episodes"]), successes=int(summary["successes"]),
        success_rate=float(summary["success_rate"]), mean_search_time=summary["mean_search_time"],
        std_search_time=summary["std_search_time"], seeds=list(summary["seeds"]), start=pair(summary["start"]),
        source=pair(summary["source"]), mean_wind=pair(summary["mean_wind"]), max_seconds=float(summary["max_seconds"]),
        workers=int(summary["workers"]), wall_seconds=float(summary["wall_seconds"]), trials=_summary_trials(summary),
        diverged=int(summary.get("diverged", 0)), wind_turn=pair(summary.get("wind_turn")))


def load_table_runs(json_path: Path | str) -> list[TableRun]:
    """The rows of a tables JSON (``write_tables``), each with the command that evaluated it (``kept_from``).

    Raises ``ValueError`` naming the file when it is not such a JSON.
    """
    json_path = Path(json_path)
    try:
        data = json.loads(json_path.read_text())
        runs = []
        for entry in data["runs"]:
            seeds = entry.get("seeds") if isinstance(entry.get("seeds"), list) and entry["seeds"] \
                and isinstance(entry["seeds"][0], dict) else None
            seed_results = None if seeds is None else [_summary_result(s) for s in seeds]
            seed_names = None if seeds is None or "name" not in seeds[0] else [s["name"] for s in seeds]
            result = _summary_result(entry) if "successes" in entry else None
            if "seed_name" in entry:  # a row of one named model (a --runs folder of one seed)
                seed_results, seed_names = [result], [entry["seed_name"]]
            models = [entry.get("model")] if seeds is None else [s.get("model") for s in seeds]
            runs.append(TableRun(entry["method"], float(entry["zeta"]), result, entry.get("skipped"),
                                 entry.get("label"), seed_results, seed_names,
                                 entry.get("kept_from", data["command"]), models))
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{str(json_path)!r} is not a tables JSON written by `sb3_plume tables --json` "
                         f"({type(exc).__name__}: {exc})") from exc
    return runs


def check_kept_protocol(kept: list[TableRun], zetas: tuple[float, ...], episodes: int, seed: int,
                        condition: WindCondition = TABLE_WIND) -> None:
    """``ValueError`` unless every row of ``kept`` at one of ``zetas`` has this trial seed, trials per cell and wind
    (``condition``; rows of files that do not record a turn ran in a steady wind)."""
    for run in kept:
        if run.zeta not in zetas:
            continue
        for result in [run.result] if run.result is not None else run.seed_results or []:
            if (result.seed, result.episodes) != (seed, episodes):
                raise ValueError(f"kept row {run.row_name!r} (zeta = {run.zeta:g}) has trial seed {result.seed} and "
                                 f"{result.episodes} trials; this table has --seed {seed} and --episodes {episodes}")
            if result.condition != condition:
                raise ValueError(f"kept row {run.row_name!r} (zeta = {run.zeta:g}) ran in a "
                                 f"{result.condition.describe()}; this table runs in a {condition.describe()} "
                                 "(--mean-wind, --wind-turn)")


def keep_rows(new: list[TableRun], kept: list[TableRun], zetas: tuple[float, ...], episodes: int,
              seed: int, condition: WindCondition = TABLE_WIND) -> list[TableRun]:
    """Per zeta, the rows of ``kept`` in their order, each replaced by the row of ``new`` with the same name
    (re-evaluated in place), then the rows of ``new`` that ``kept`` does not hold.

    Kept rows must come from the same protocol (:func:`check_kept_protocol`).
    """
    fresh = {(r.row_name, r.zeta): r for r in new}
    check_kept_protocol([r for r in kept if (r.row_name, r.zeta) not in fresh], zetas, episodes, seed, condition)
    rows = []
    for zeta in zetas:
        names = set()
        for run in (r for r in kept if r.zeta == zeta):
            if run.row_name not in names:  # the first of duplicate names (two kept files) wins
                names.add(run.row_name)
                rows.append(fresh.get((run.row_name, zeta), run))
        rows += [r for r in new if r.zeta == zeta and r.row_name not in names]
    return rows


@dataclass
class ExtraRow:
    """An extra table row: ``method`` evaluated with each of ``models`` (one per seed), under ``label``.

    ``seed_names`` (one per model, e.g. "seed 3") asks for per-seed rows and the bootstrap interval. For a
    hand-coded method, ``models`` holds one JSON object of its constructor arguments instead of paths.
    """

    label: str
    method: str
    models: list[str]
    seed_names: list[str] | None = None

    @classmethod
    def parse(cls, text: str) -> ExtraRow:
        """``"LABEL=METHOD:PATH[,PATH...]"`` or, for a hand-coded method, ``"LABEL=METHOD:{JSON arguments}"``
        -> ExtraRow (``ValueError`` naming the expected form)."""
        label, sep, rest = text.partition("=")
        method, sep2, paths = rest.partition(":")
        if not (sep and sep2 and label and method and paths):
            raise ValueError(f"--extra {text!r} must be LABEL=METHOD:PATH[,PATH...] or LABEL=METHOD:{{JSON}}")
        if method in NAVIGATOR_METHODS:
            navigator_arguments(paths, f"--extra {text!r}", method)
            return cls(label, method, [paths])
        return cls(label, method, paths.split(","))


def evaluate_extra_rows(rows: list[ExtraRow], zetas: tuple[float, ...], episodes: int, seed: int,
                        workers: int | None, progress: bool = True,
                        condition: WindCondition = TABLE_WIND) -> list[TableRun]:
    """One TableRun per row and zeta, each with the results of every model of the row, in the wind ``condition``
    (default: the Table's)."""
    runs = []
    for zeta in zetas:
        for row in rows:
            results = []
            for path in row.models:
                config = EvaluationConfig(episodes=episodes, zeta=zeta, seed=seed, workers=workers, progress=progress,
                                          keep_trajectories=False, **condition.settings())
                spec = (PolicySpec(row.method, kwargs=navigator_arguments(path, row.label, row.method))
                        if row.method in NAVIGATOR_METHODS else PolicySpec(row.method, model_path=path))
                results.append(evaluate(spec, config, method=row.method))
            runs.append(TableRun(row.method, zeta, results[0] if len(results) == 1 else None, label=row.label,
                                 seed_results=results, seed_names=row.seed_names,
                                 models=[model_identity(row.method, path) for path in row.models]))
    return runs


#: Run folders of a sweep: ``<algo>_seed<S>`` (the layout of ``sb3_plume train`` and ``sb3_plume sweep``).
RUN_FOLDER = re.compile(r"^(?P<algo>.+)_seed(?P<seed>\d+)$")


def runs_rows(folder: Path | str) -> list[ExtraRow]:
    """One row per algorithm found in ``folder``: its ``<algo>_seed<S>`` runs, each by its last trained stage.

    A run whose stages differ from the others' (an unfinished curriculum) is named with its stage. Raises
    ``FileNotFoundError`` when ``folder`` holds no trained run.
    """
    folder = Path(folder)
    found: dict[str, list[tuple[int, int, Path]]] = {}
    for run in sorted(folder.iterdir()) if folder.is_dir() else []:
        match = RUN_FOLDER.match(run.name)
        if match is None or match["algo"] not in MODEL_METHODS:
            continue
        stages = sorted(int(m.parent.name[5:]) for m in run.glob("stage*/model.zip") if m.parent.name[5:].isdigit())
        if stages:
            found.setdefault(match["algo"], []).append((int(match["seed"]), stages[-1], run / f"stage{stages[-1]}"))
    if not found:
        raise FileNotFoundError(f"no trained runs (<algo>_seed<S>/stage<K>/model.zip) in {str(folder)!r}")
    rows = []
    for algo in sorted(found, key=lambda a: TABLE_METHODS.index(a) if a in TABLE_METHODS else len(TABLE_METHODS)):
        runs = sorted(found[algo])
        last = max(stage for _, stage, _ in runs)
        names = [f"seed {seed}" + ("" if stage == last else f" (stage {stage})") for seed, stage, _ in runs]
        label = f"{METHOD_NAMES.get(algo, algo)}, {len(runs)} seed{'s' if len(runs) > 1 else ''}"
        rows.append(ExtraRow(label, algo, [str(path / "model.zip") for _, _, path in runs], names))
    return rows


def seed_aggregates(results: list[EvaluationResult]) -> dict[str, SeedStatistics | None]:
    """Success rate and mean search time over seeds (seeds that never found the source have no time)."""
    return {"success_rate": seed_statistics([r.success_rate for r in results]),
            "mean_search_time": seed_statistics([r.mean_search_time for r in results
                                                 if r.mean_search_time is not None])}


def regenerate_tables(
    models: dict[str, str], methods: tuple[str, ...] = TABLE_METHODS, zetas: tuple[float, ...] = (2.0, 5.0),
    episodes: int = 100, seed: int = 0, workers: int | None = None, progress: bool = True,
    condition: WindCondition = TABLE_WIND,
) -> list[TableRun]:
    """Evaluate ``methods`` at each of ``zetas`` under the Table protocol, in the wind ``condition`` (default: the
    Table's).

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
                                      keep_trajectories=False, **condition.settings())
            runs.append(TableRun(method, zeta, evaluate(spec, config, method=method),
                                 models=[model_identity(method, models.get(method))]))
    return runs


def _seed_cell(results: list[EvaluationResult], interval: bool = False) -> tuple[str, str, str]:
    """Mean ± std over seeds (ddof 0) of the successes and of each seed's mean time, per-seed values after.

    :param interval: add the bootstrap 95 % interval of both means
    """
    import numpy as np

    counts = seed_statistics([r.successes for r in results])
    means = seed_statistics([r.mean_search_time for r in results if r.mean_search_time is not None])
    stds = np.array([r.std_search_time for r in results if r.std_search_time is not None], dtype=float)
    per_seed = ", ".join(str(r.successes) for r in results)
    success = f"{counts.mean:.1f} ± {counts.std:.1f} /{results[0].episodes} ({per_seed})"
    mean = "—" if means is None else f"{means.mean:.2f} ± {means.std:.2f}"
    if interval:
        success += f", 95% CI {counts.ci_low:.1f}–{counts.ci_high:.1f}"
        mean += "" if means is None else f", 95% CI {means.ci_low:.2f}–{means.ci_high:.2f}"
    return success, mean, "—" if stds.size == 0 else f"{stds.mean():.2f}"


def _cell(result: EvaluationResult | None, skipped: str | None) -> tuple[str, str, str]:
    if result is None:
        return (f"— ({skipped})", "—", "—")
    mean = "—" if result.mean_search_time is None else f"{result.mean_search_time:.2f}"
    std = "—" if result.std_search_time is None else f"{result.std_search_time:.2f}"
    return (f"{result.successes}/{result.episodes}", mean, std)


def tables_markdown(runs: list[TableRun], command: str, notes: str | None = None,
                    condition: WindCondition = TABLE_WIND) -> str:
    """Markdown with one table per zeta: ours and the paper's, row by row.

    Rows kept from an earlier run (``kept_from``) are marked and their commands listed; ``notes`` (Markdown)
    follows the command. In a wind ``condition`` other than the Table's, the title and the protocol line name that
    wind and the paper's columns are left out (its trials ran in the Table's wind).
    """
    table = condition.is_table
    title = "Tables I-II, regenerated" if table else "Tables I-II's trials in another wind (not the paper's protocol)"
    lines = [f"# {title}", "", f"Command: `{command}`", ""]
    earlier = list(dict.fromkeys(r.kept_from for r in runs if r.kept_from is not None))
    if earlier:
        lines += ["Rows marked [k] were kept from an earlier run with the same trial seed, trials and wind (`--keep`), "
                  "evaluated by " + ("this command" if len(earlier) == 1 else "these commands") + ":", ""]
        lines += [f"- [k{k + 1}] `{text}`" if len(earlier) > 1 else f"- `{text}`" for k, text in enumerate(earlier)]
        lines.append("")
    if notes:
        lines += [notes.strip(), ""]
    wind = "U0 = (1, 0) m/s" if table else condition.describe()
    lines += [f"Protocol: start (80, -40) m, source (20, 0) m, {wind}, 400 s per trial. Mean and std "
              "of the search time are over successful trials; the search time includes the zigzag pre-search."
              + ("" if table else " The paper's columns are left out: its trials ran in a steady U0 = (1, 0) m/s."),
              ""]
    header = "| method | success | mean time (s) | std (s) |" + (" paper: success | paper: mean | paper: std |"
                                                              if table else "")
    for zeta in sorted({r.zeta for r in runs}):
        name = "Table I (laminar)" if zeta == 2.0 else "Table II (turbulent)" if zeta == 5.0 else "Table"
        heading = f"{name}, zeta = {zeta:g}" if table else f"zeta = {zeta:g}" + {
            2.0: " (Table I's, laminar)", 5.0: " (Table II's, turbulent)"}.get(zeta, "")
        lines += [f"## {heading}", "", header, "|" + "---|" * (7 if table else 4)]
        for run in (r for r in runs if r.zeta == zeta):
            if run.seed_results is not None and len(run.seed_results) > 1:
                ours = _seed_cell(run.seed_results, interval=run.seed_names is not None)
            else:
                ours = _cell(run.result, run.skipped)
            paper = PAPER_TABLES.get(zeta, {}).get(run.method)
            theirs = () if not table else ("—", "—", "—") if paper is None else (
                f"{paper[0]}/100", f"{paper[1]:.2f}", f"{paper[2]:.2f}")
            name = run.row_name
            if run.kept_from is not None:
                name += " [k]" if len(earlier) == 1 else f" [k{earlier.index(run.kept_from) + 1}]"
            lines.append(f"| {name} | " + " | ".join(ours + theirs) + " |")
            if run.seed_names is not None and run.seed_results is not None:
                for seed_name, result in zip(run.seed_names, run.seed_results, strict=True):
                    lines.append(f"| ↳ {seed_name} | " + " | ".join(_cell(result, None) + ("—",) * len(theirs))
                                 + " |")
        lines.append("")
    return "\n".join(lines)


def compact_json(value: Any, indent: str = "") -> str:
    """``value`` as indented JSON, with each list of plain values (trial seeds, per-trial columns) on one line."""
    inner = indent + "  "
    if isinstance(value, dict) and value:
        items = [f"{inner}{json.dumps(str(key))}: {compact_json(item, inner)}" for key, item in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + indent + "}"
    if isinstance(value, list) and any(isinstance(item, dict | list) for item in value):
        return "[\n" + ",\n".join(inner + compact_json(item, inner) for item in value) + "\n" + indent + "]"
    return json.dumps(value)


def _result_entry(result: EvaluationResult, model: dict[str, Any] | None) -> dict[str, Any]:
    """A result's summary, its model's identity and its trials, as the tables JSON holds them."""
    entry = result.to_dict()
    entry.pop("trials")
    if model is not None:
        entry["model"] = model
    entry["trials"] = trial_columns(result)
    return entry


def write_tables(runs: list[TableRun], markdown_path: Path, json_path: Path | None, command: str,
                 notes: str | None = None, condition: WindCondition = TABLE_WIND) -> None:
    """Write the Markdown tables and, with ``json_path``, the wind ``condition`` and every row's summary, model and
    per-trial outcomes.

    A row of several models (seeds) keeps each model's identity and trials under ``seeds``; a row of one keeps
    them beside its summary. Each summary records its mean wind and wind turn.
    """
    markdown_path.parent.mkdir(parents=True, exist_ok=True)
    markdown_path.write_text(tables_markdown(runs, command, notes, condition))
    if json_path is not None:
        data: list[dict[str, Any]] = []
        for run in runs:
            entry: dict[str, Any] = {"method": run.method, "zeta": run.zeta, "skipped": run.skipped}
            if run.label is not None:
                entry["label"] = run.label
            if run.kept_from is not None:
                entry["kept_from"] = run.kept_from
            models = run.models or [None] * len(run.seed_results or [run.result])
            if run.seed_results is not None and len(run.seed_results) == 1:
                # One model: its summary, model and trials are the row's own, below ("seeds" there is the trial
                # seeds of the summary), and its name sits beside them.
                if run.seed_names is not None:
                    entry["seed_name"] = run.seed_names[0]
            elif run.seed_results is not None:
                entry["seeds"] = []
                for k, result in enumerate(run.seed_results):
                    summary = _result_entry(result, models[k])
                    if run.seed_names is not None:
                        summary["name"] = run.seed_names[k]
                    entry["seeds"].append(summary)
                if run.seed_names is not None:
                    entry["over_seeds"] = {name: None if stats is None else stats.to_dict()
                                           for name, stats in seed_aggregates(run.seed_results).items()}
            if run.result is not None:
                entry.update(_result_entry(run.result, models[0]))
            data.append(entry)
        from sb3_plume.experiments.provenance import cpu_name

        # The CPU of the rows this run evaluated (kept rows name the command that measured them).
        json_path.write_text(compact_json({"command": command, "cpu": cpu_name(), "condition": condition.to_dict(),
                                           "runs": data}) + "\n")
