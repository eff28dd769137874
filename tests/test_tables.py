"""``sb3_plume tables``: the paper's rows, extra rows and rows aggregated over seeds."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from sb3_plume.experiments.tables import ExtraRow


def test_extra_row_parses_label_method_and_seed_models():
    row = ExtraRow.parse("RecurrentTD3, 3 seeds=rtd3:runs/a.zip,pretrained:rtd3_plume")
    assert (row.label, row.method) == ("RecurrentTD3, 3 seeds", "rtd3")
    assert row.models == ["runs/a.zip", "pretrained:rtd3_plume"]
    with pytest.raises(ValueError, match="LABEL=METHOD:PATH"):
        ExtraRow.parse("no-method")


def test_extra_row_of_a_navigator_keeps_its_json_arguments_whole():
    row = ExtraRow.parse('Surge-cast, walls=surge-cast:{"wall_margin": 6, "lost_time": 3}')
    assert (row.method, row.models) == ("surge-cast", ['{"wall_margin": 6, "lost_time": 3}'])  # not split at ","
    with pytest.raises(ValueError, match="unexpected keyword argument 'wal'"):
        ExtraRow.parse('x=surge-cast:{"wal": 6}')
    with pytest.raises(ValueError, match="not a JSON object of surge-cast arguments"):
        ExtraRow.parse("x=surge-cast:runs/model.zip")


def test_tables_with_a_row_over_seeds(tmp_path):
    md, js = tmp_path / "t.md", tmp_path / "t.json"
    cmd = [sys.executable, "-m", "sb3_plume", "tables", "--methods", "surge-cast", "--zetas", "2", "--episodes", "2",
           "--workers", "1", "--extra", "Two seeds=rtd3:pretrained:rtd3_plume,pretrained:rtd3_plume",
           "--out", str(md), "--json", str(js)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    text = md.read_text()
    assert "| Surge-cast | " in text and "| Two seeds | " in text
    row = next(line for line in text.splitlines() if line.startswith("| Two seeds"))
    # The same model twice: identical per-seed counts and a zero spread over seeds.
    counts = row.split("(")[1].split(")")[0].split(", ")
    assert counts[0] == counts[1] and "± 0.0 /2" in row
    data = json.loads(js.read_text())
    extra = next(r for r in data["runs"] if r.get("label") == "Two seeds")
    assert len(extra["seeds"]) == 2


def test_keep_carries_earlier_rows_with_their_command_and_refuses_another_protocol(tmp_path):
    """Rows of an earlier run come back with the same cells, marked, beside the rows evaluated now."""
    first_md, first_js = tmp_path / "first.md", tmp_path / "first.json"
    base = [sys.executable, "-m", "sb3_plume", "tables", "--zetas", "2", "--episodes", "2", "--workers", "1"]
    done = subprocess.run([*base, "--methods", "zigzag", "--extra", "Two seeds=rtd3:pretrained:rtd3_plume,"
                           "pretrained:rtd3_plume", "--out", str(first_md), "--json", str(first_js)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    old_rows = {line.split(" | ")[0]: line for line in first_md.read_text().splitlines() if line.startswith("| ")}
    notes = tmp_path / "notes.md"
    notes.write_text("The row Surge-cast is new.\n")
    md, js = tmp_path / "t.md", tmp_path / "t.json"
    done = subprocess.run([*base, "--methods", "surge-cast", "zigzag", "--keep", str(first_js), "--notes", str(notes),
                           "--out", str(md), "--json", str(js)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    text = md.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| ")][1:]
    # Zigzag re-evaluated in its old place, the kept row after it, the new row last.
    assert [r.split(" | ")[0] for r in rows] == ["| Zigzag", "| Two seeds [k]", "| Surge-cast"]
    assert rows[0] == old_rows["| Zigzag"] and rows[1] == old_rows["| Two seeds"].replace("| Two seeds |",
                                                                                          "| Two seeds [k] |")
    assert "The row Surge-cast is new." in text and "--extra 'Two seeds=rtd3" in text  # the earlier command
    kept = next(r for r in json.loads(js.read_text())["runs"] if r.get("label") == "Two seeds")
    assert "--extra 'Two seeds=rtd3" in kept["kept_from"] and len(kept["seeds"]) == 2
    for bad, message in (([*base[:-4], "--episodes", "3", "--workers", "1"], "has trial seed 1 and 2 trials"),
                         ([*base[:-2], "--workers", "1"], None)):
        if message is None:
            first_js.write_text("{}")
            message = "is not a tables JSON written by"
        done = subprocess.run([*bad, "--methods", "--keep", str(first_js), "--out", str(md), "--json", str(js)],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode != 0 and message in done.stderr and "Traceback" not in done.stderr


def tables_args(*argv: str):
    from sb3_plume.cli.main import build_parser

    return build_parser().parse_args(["tables", *argv])


def test_default_tables_have_one_row_per_method_with_its_shipped_agent_and_label():
    """Without arguments: the paper's five methods, then the extra ones, each learned one with its default agent and
    its method's label; rtd3 is the paper's end-to-end RL, rtd3-residual RL on top of surge-cast, each a row of its
    own, and only the teacher's row is added (no trial runs here)."""
    from sb3_plume.cli.tables import TEACHER_LABEL, extra_rows, method_models
    from sb3_plume.experiments.tables import METHOD_NAMES, TABLE_METHODS, TableRun

    args = tables_args()
    assert args.methods[:5] == list(TABLE_METHODS)  # the paper's rows first, in its order
    assert args.methods.index("rtd3-residual") > args.methods.index("rtd3")
    assert method_models(args) == {"rtd3": "pretrained:rtd3_wind_frame_plume",
                                   "rtd3-residual": "pretrained:rtd3_residual_plume",
                                   "dagger": "pretrained:rtd3_dagger_plume", "td3": "pretrained:td3_plume",
                                   "rdpg": "pretrained:rdpg_plume"}
    names = [TableRun(m, 2.0, None).row_name for m in args.methods] + [row.label for row in extra_rows(args)]
    assert names == ["Moth-inspired", "Bayesian inference", "TD3", "RDPG", "Recurrent TD3", "Surge-cast", "Infotaxis",
                     METHOD_NAMES["rtd3-residual"], METHOD_NAMES["dagger"], TEACHER_LABEL]
    assert len(set(names)) == len(names)
    assert "RL residual on surge-cast" in METHOD_NAMES["rtd3-residual"] and "no RL" in METHOD_NAMES["dagger"]
    # --rtd3-residual PATH replaces that row's model only; a method left out has no model and no row.
    args = tables_args("--methods", "rtd3", "rtd3-residual", "--rtd3-residual", "runs/r/stage1/model.zip")
    assert method_models(args) == {"rtd3": "pretrained:rtd3_wind_frame_plume",
                                   "rtd3-residual": "runs/r/stage1/model.zip"}
    assert extra_rows(args) == []
    only = tables_args("--methods", "rtd3-residual")
    assert method_models(only) == {"rtd3-residual": "pretrained:rtd3_residual_plume"}


def test_rtd3_and_rtd3_residual_rows_are_their_agents_with_their_labels(tmp_path):
    """One trial each through the command: the two rows, labelled by their methods, each with its shipped agent, and
    the paper's columns beside rtd3's only."""
    from sb3_plume.experiments.tables import METHOD_NAMES

    md, js = tmp_path / "t.md", tmp_path / "t.json"
    cmd = [sys.executable, "-m", "sb3_plume", "tables", "--methods", "rtd3", "rtd3-residual", "--zetas", "2",
           "--episodes", "1", "--workers", "1", "--out", str(md), "--json", str(js)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    rows = [line for line in md.read_text().splitlines() if line.startswith("| ")][1:]
    assert [row.split(" | ")[0] for row in rows] == ["| Recurrent TD3", "| " + METHOD_NAMES["rtd3-residual"]]
    assert rows[0].endswith("| 100/100 | 101.05 | 36.04 |") and rows[1].endswith("| — | — | — |")
    data = json.loads(js.read_text())["runs"]
    assert [(r["method"], r["model"]["model"]) for r in data] == [("rtd3", "pretrained:rtd3_wind_frame_plume"),
                                                                   ("rtd3-residual", "pretrained:rtd3_residual_plume")]
    assert all("label" not in r for r in data)  # the method's own label, no special case


def test_tables_json_keeps_each_rows_trials_and_model_and_keep_carries_them(tmp_path):
    import hashlib

    from sb3_plume import pretrained
    from sb3_plume.cli.main import main

    first = tmp_path / "first.json"
    assert main(["tables", "--methods", "surge-cast", "rtd3", "--rtd3", "pretrained:rtd3_plume", "--zetas", "2",
                 "--episodes", "3", "--workers", "1", "--extra", "Two seeds=rtd3:pretrained:rtd3_plume,"
                 "pretrained:rtd3_plume", "--out", str(tmp_path / "first.md"), "--json", str(first)]) == 0
    rows = {r.get("label", r["method"]): r for r in json.loads(first.read_text())["runs"]}
    navigator, agent, seeds = rows["surge-cast"], rows["rtd3"], rows["Two seeds"]
    for row in (navigator, agent):
        trials = row["trials"]
        assert len(trials["outcome"]) == len(trials["end_time"]) == 3
        assert sum(o == "found" for o in trials["outcome"]) == row["successes"]
        assert all((s is None) == (o != "found") for o, s in zip(trials["outcome"], trials["search_time"], strict=True))
    assert "model" not in navigator  # a navigator with its recorded parameters
    weights = (pretrained.path("rtd3_plume") / "policy.pt").read_bytes()
    assert agent["model"] == {"model": "pretrained:rtd3_plume", "weights_sha256": hashlib.sha256(weights).hexdigest()}
    # The same agent on the same trial seed gives the same trials, row after row.
    assert [s["model"] for s in seeds["seeds"]] == [agent["model"]] * 2
    assert [s["trials"] for s in seeds["seeds"]] == [agent["trials"]] * 2
    kept = tmp_path / "kept.json"
    assert main(["tables", "--methods", "--zetas", "2", "--episodes", "3", "--keep", str(first),
                 "--out", str(tmp_path / "kept.md"), "--json", str(kept)]) == 0
    again = {r.get("label", r["method"]): r for r in json.loads(kept.read_text())["runs"]}
    for name, row in rows.items():
        assert {k: v for k, v in again[name].items() if k != "kept_from"} == row, name


def test_a_row_of_one_named_seed_keeps_its_name_and_trial_seeds_through_the_json(tmp_path):
    """A --runs folder of one seed: its row's JSON keeps the seed's name beside the summary's trial seeds, and a
    --keep of that file gives back the "↳ seed 3" line."""
    from sb3_plume.experiments.evaluation import EvaluationConfig
    from sb3_plume.experiments.tables import TableRun, load_table_runs, tables_markdown, write_tables

    result = fake_result("rtd3", EvaluationConfig(episodes=1, seed=1), "found")
    row = TableRun("rtd3", 2.0, result, label="Recurrent TD3, 1 seed", seed_results=[result], seed_names=["seed 3"])
    md, js = tmp_path / "t.md", tmp_path / "t.json"
    write_tables([row], md, js, "cmd")
    entry = json.loads(js.read_text())["runs"][0]
    assert entry["seed_name"] == "seed 3" and entry["seeds"] == [7]  # the trial's seed, not overwritten
    (kept,) = load_table_runs(js)
    assert kept.seed_names == ["seed 3"] and kept.seed_results[0].seeds == [7] and kept.result.seeds == [7]
    assert "| ↳ seed 3 |" in tables_markdown([kept], "cmd") and "| ↳ seed 3 |" in md.read_text()


# ---------------------------------------------------------------------- another wind: --mean-wind, --wind-turn
TURN = (60.0, 90.0)
DIAGONAL = ("0.7071", "-0.7071")


def fake_result(method: str, config, outcome: str = "timeout"):
    """A one-trial result of ``config`` without running it."""
    from sb3_plume.experiments.evaluation import TrialRecord, summarise

    found = outcome == "found"
    record = TrialRecord(0, 7, found, outcome, 100.0 if found else None, 100.0 if found else 400.0, 0.0, None,
                         (80.0, -40.0), (20.0, 0.0))
    return summarise(method, config, [record], 1, 0.0)


def test_the_wind_reaches_every_row_and_each_row_records_it(tmp_path, monkeypatch):
    """Method rows, the teacher's, --extra and --runs rows all run in --mean-wind with --wind-turn; the JSON records
    the wind at the top and in each row's summary, and the Markdown names it and leaves the paper's columns out."""
    import sb3_plume.experiments.tables as tables
    from sb3_plume.cli.main import main
    from sb3_plume.experiments.evaluation import WindCondition

    seen = []

    def evaluate(spec, config, method=None):
        seen.append((method, config))
        return fake_result(method, config)

    monkeypatch.setattr(tables, "evaluate", evaluate)
    monkeypatch.setattr(tables, "runs_rows", lambda folder: [
        tables.ExtraRow("Recurrent TD3, 1 seed", "rtd3", ["pretrained:rtd3_plume"], ["seed 0"])])
    md, js = tmp_path / "t.md", tmp_path / "t.json"
    assert main(["tables", "--methods", "surge-cast", "rtd3", "dagger", "--zetas", "2", "--episodes", "1",
                 "--extra", 'Walls=surge-cast:{"wall_margin": 6}', "--runs", str(tmp_path),
                 "--mean-wind", *DIAGONAL, "--wind-turn", "60", "90", "--out", str(md), "--json", str(js)]) == 0
    assert [method for method, _ in seen] == ["surge-cast", "rtd3", "dagger", "surge-cast", "surge-cast", "rtd3"]
    for _, config in seen:
        assert config.mean_wind == (0.7071, -0.7071) and config.env_kwargs == {"episodes": {"wind_turn": TURN}}
        assert WindCondition.of(config) == WindCondition((0.7071, -0.7071), TURN)
    data = json.loads(js.read_text())
    assert data["condition"] == {"mean_wind": [0.7071, -0.7071], "wind_turn": [60.0, 90.0]}
    summaries = [s for row in data["runs"] for s in [row, *row["seeds"]] if isinstance(s, dict)]
    assert len(summaries) == 6  # one per row (the --runs row's one seed is its own summary)
    assert all((s["mean_wind"], s["wind_turn"]) == ([0.7071, -0.7071], [60.0, 90.0]) for s in summaries)
    text = md.read_text()
    assert text.startswith("# Tables I-II's trials in another wind (not the paper's protocol)")
    assert "mean wind (0.7071, -0.7071) m/s, turned by +90 deg at 60 s, 400 s per trial" in text
    assert "paper:" not in text and "101.05" not in text and "Table I (laminar)" not in text
    rows = [line for line in text.splitlines() if line.startswith("| ")]
    assert all(line.count(" | ") == 3 for line in rows), rows  # four columns, the seed's row too
    assert any(line.startswith("| ↳ seed 0 |") for line in rows)


def test_the_paper_columns_stay_in_the_tables_wind_and_go_in_another():
    from sb3_plume.experiments.evaluation import EvaluationConfig, WindCondition
    from sb3_plume.experiments.tables import TableRun, tables_markdown

    runs = [TableRun("rtd3", 2.0, fake_result("rtd3", EvaluationConfig(episodes=1, seed=1), "found"))]
    table = tables_markdown(runs, "cmd")
    assert table.startswith("# Tables I-II, regenerated") and "U0 = (1, 0) m/s, 400 s per trial" in table
    assert "| Recurrent TD3 | 1/1 | 100.00 | 0.00 | 100/100 | 101.05 | 36.04 |" in table
    assert tables_markdown(runs, "cmd", condition=WindCondition()) == table
    for condition, words in ((WindCondition((0.0, 1.0)), "mean wind (0, 1) m/s, steady"),
                             (WindCondition(wind_turn=(1.0, -45.0)), "mean wind (1, 0) m/s, turned by -45 deg at 1 s")):
        other = tables_markdown(runs, "cmd", condition=condition)
        assert "| Recurrent TD3 | 1/1 | 100.00 | 0.00 |\n" in other and "101.05" not in other
        assert f"Protocol: start (80, -40) m, source (20, 0) m, {words}, 400 s" in other
        assert "## zeta = 2 (Table I's, laminar)" in other and "regenerated" not in other


def test_a_turn_early_in_each_trial_changes_the_trials_of_the_same_seed(tmp_path):
    """Real trials: surge-cast on trial seed 1, in the Table's wind and with the wind turned by 90 deg at 1 s."""
    from sb3_plume.cli.main import main

    outcomes = {}
    for name, wind in (("table", []), ("turned", ["--wind-turn", "1", "90"])):
        js = tmp_path / f"{name}.json"
        assert main(["tables", "--methods", "surge-cast", "--zetas", "2", "--episodes", "1", "--workers", "1",
                     *wind, "--out", str(tmp_path / f"{name}.md"), "--json", str(js)]) == 0
        row, = json.loads(js.read_text())["runs"]
        outcomes[name] = row
    table, turned = outcomes["table"], outcomes["turned"]
    assert table["seeds"] == turned["seeds"]  # the same trial
    assert (table["wind_turn"], turned["wind_turn"]) == (None, [1.0, 90.0])
    assert table["trials"] != turned["trials"], (table["trials"], turned["trials"])


def test_a_models_recorded_env_keywords_keep_the_protocols_wind_turn():
    """The env of a trial joins the protocol's keywords with the policy's (a shipped agent's recorded
    ``zigzag_presearch``, a policy's ``sensor``/``episodes`` fields) field by field: the turn is kept."""
    from sb3_plume.experiments.evaluation import EvaluationConfig, WindCondition, make_env
    from sb3_plume.experiments.policies import PolicySpec

    config = EvaluationConfig(episodes=1, **WindCondition((0.7071, -0.7071), TURN).settings())
    residual = PolicySpec("rtd3-residual", model_path="pretrained:rtd3_residual_plume").build()
    assert residual.zigzag_presearch is False  # recorded with the agent

    class Recorded:
        zigzag_presearch = True
        env_kwargs = {"sensor": {"delta_max": 400.0}, "episodes": {"start_margin": 6.0}}

    for policy in (residual, Recorded()):
        task = make_env(config, policy).unwrapped.task
        assert task.task.episodes.wind_turn == TURN
        np.testing.assert_allclose(task.sim.mean_wind[0], [0.7071, -0.7071])
    assert task.task.sensor.delta_max == 400.0 and task.task.episodes.start_margin == 6.0


def write_kept(path, condition=None, seed: int = 1):
    """A tables JSON of one surge-cast row (trial seed 1, one trial) measured in ``condition`` (default: the
    Table's)."""
    from sb3_plume.experiments.evaluation import EvaluationConfig, WindCondition
    from sb3_plume.experiments.tables import TableRun, write_tables

    condition = condition or WindCondition()
    config = EvaluationConfig(episodes=1, seed=seed, **condition.settings())
    write_tables([TableRun("surge-cast", 2.0, fake_result("surge-cast", config))], path.with_suffix(".md"), path,
                 "sb3_plume tables --earlier", condition=condition)


@pytest.mark.parametrize("kept_wind, wind, message", [
    (None, ["--wind-turn", "60", "90"], "kept row 'Surge-cast' (zeta = 2) ran in a mean wind (1, 0) m/s, steady; "
     "this table runs in a mean wind (1, 0) m/s, turned by +90 deg at 60 s (--mean-wind, --wind-turn)"),
    ("turn", [], "ran in a mean wind (0.7071, -0.7071) m/s, turned by +90 deg at 60 s; this table runs in a mean "
     "wind (1, 0) m/s, steady"),
    ("turn", ["--mean-wind", *DIAGONAL, "--wind-turn", "60", "45"], "turned by +90 deg at 60 s; this table runs in "
     "a mean wind (0.7071, -0.7071) m/s, turned by +45 deg at 60 s"),
    ("turn", ["--mean-wind", "0.7071", "0.7071", "--wind-turn", "60", "90"], "this table runs in a mean wind "
     "(0.7071, 0.7071) m/s, turned by +90 deg"),
])
def test_keep_refuses_rows_measured_in_another_wind(tmp_path, monkeypatch, kept_wind, wind, message):
    import sb3_plume.experiments.tables as tables
    from sb3_plume.cli.main import main
    from sb3_plume.experiments.evaluation import WindCondition

    monkeypatch.setattr(tables, "evaluate", lambda *a, **k: pytest.fail("a trial ran"))
    kept = tmp_path / "kept.json"
    write_kept(kept, WindCondition((0.7071, -0.7071), TURN) if kept_wind else None)
    with pytest.raises(SystemExit) as exit_:
        main(["tables", "--methods", "--zetas", "2", "--episodes", "1", "--keep", str(kept), *wind,
              "--out", str(tmp_path / "t.md"), "--json", str(tmp_path / "t.json")])
    assert str(exit_.value.code).startswith("sb3_plume tables: kept row") and message in str(exit_.value.code)
    assert "\n" not in str(exit_.value.code)


def test_keep_carries_rows_of_the_same_wind_and_of_files_that_record_no_turn(tmp_path):
    from sb3_plume.cli.main import main
    from sb3_plume.experiments.evaluation import WindCondition

    kept = tmp_path / "kept.json"
    write_kept(kept, WindCondition((0.7071, -0.7071), TURN))
    md, js = tmp_path / "t.md", tmp_path / "t.json"
    assert main(["tables", "--methods", "--zetas", "2", "--episodes", "1", "--keep", str(kept),
                 "--mean-wind", *DIAGONAL, "--wind-turn", "60", "90", "--out", str(md), "--json", str(js)]) == 0
    data = json.loads(js.read_text())
    assert data["condition"]["wind_turn"] == [60.0, 90.0] and data["runs"][0]["wind_turn"] == [60.0, 90.0]
    assert "| Surge-cast [k] | 0/1 |" in md.read_text() and "paper:" not in md.read_text()
    # A file written before the wind was recorded (no "condition", no "wind_turn"): a steady wind, the Table's.
    write_kept(kept)
    old = json.loads(kept.read_text())
    del old["condition"]
    del old["runs"][0]["wind_turn"]
    kept.write_text(json.dumps(old))
    assert main(["tables", "--methods", "--zetas", "2", "--episodes", "1", "--keep", str(kept),
                 "--out", str(md), "--json", str(js)]) == 0
    assert json.loads(js.read_text())["condition"] == {"mean_wind": [1.0, 0.0], "wind_turn": None}
    with pytest.raises(SystemExit, match="ran in a mean wind \\(1, 0\\) m/s, steady"):
        main(["tables", "--methods", "--zetas", "2", "--episodes", "1", "--keep", str(kept), "--mean-wind", "0", "1",
              "--out", str(md), "--json", str(js)])


@pytest.mark.parametrize("wind, message", [
    (["--mean-wind", "nan", "0"], "--mean-wind nan 0: mean_wind[0] (U0_x)=nan is outside the accepted range "
                                  "[-20.0, 20.0]"),
    (["--mean-wind", "1", "inf"], "--mean-wind 1 inf: mean_wind[1] (U0_y)=inf is outside the accepted range"),
    (["--mean-wind", "0", "0"], "--mean-wind 0 0: mean_wind=(0.0, 0.0) has no direction: its speed must be above 0 "
                                "m/s (each component in [-20, 20] m/s)"),
    (["--mean-wind", "25", "0"], "--mean-wind 25 0: mean_wind[0] (U0_x)=25.0 is outside the accepted range"),
    (["--mean-wind", "8", "0"], "--mean-wind 8 0: mean_wind=(8.0, 0.0) is too strong for the simulator's wind "
                                "scheme at zeta=5"),
    (["--wind-turn", "-5", "90"], "--wind-turn -5 90: wind_turn=(-5.0, 90.0) must be None or (seconds, degrees) "
                                  "with 0 < seconds <= 1000000 and -180 <= degrees <= 180"),
    (["--wind-turn", "60", "400"], "--wind-turn 60 400: wind_turn=(60.0, 400.0) must be None or (seconds, degrees) "
                                   "with 0 < seconds"),
    (["--wind-turn", "60", "-270"], "--wind-turn 60 -270: wind_turn=(60.0, -270.0) must be None"),
    (["--wind-turn", "nan", "90"], "--wind-turn nan 90: wind_turn=(nan, 90.0) must be None"),
])
def test_a_bad_wind_is_one_line_before_any_trial(tmp_path, monkeypatch, wind, message):
    import sb3_plume.experiments.tables as tables
    from sb3_plume.cli.main import main

    monkeypatch.setattr(tables, "evaluate", lambda *a, **k: pytest.fail("a trial ran"))
    with pytest.raises(SystemExit) as exit_:
        main(["tables", "--methods", "surge-cast", "--episodes", "1", *wind,
              "--out", str(tmp_path / "t.md"), "--json", str(tmp_path / "t.json")])
    assert str(exit_.value.code).startswith(f"sb3_plume tables: {message}"), exit_.value.code
    assert "\n" not in str(exit_.value.code) and not (tmp_path / "t.md").exists()


def test_a_bad_wind_from_the_command_line_is_one_line_without_a_traceback(tmp_path):
    done = subprocess.run([sys.executable, "-m", "sb3_plume", "tables", "--methods", "surge-cast", "--mean-wind", "0",
                           "0", "--out", str(tmp_path / "t.md"), "--json", str(tmp_path / "t.json")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines() == ["sb3_plume tables: --mean-wind 0 0: mean_wind=(0.0, 0.0) has no "
                                                "direction: its speed must be above 0 m/s (each component in "
                                                "[-20, 20] m/s)"]


def test_an_exported_agents_readme_names_the_wind_of_its_table_rows():
    from sb3_plume.experiments.provenance import table_lines

    row = {"method": "rtd3", "zeta": 2.0, "successes": 1, "episodes": 1, "mean_search_time": 90.0,
           "std_search_time": 0.0}
    evaluation = {"command": "sb3_plume tables --rtd3 runs/a.zip", "runs": [row]}  # written before the wind option
    assert table_lines(evaluation, "rtd3", "runs/a.zip")[0] == "Table protocol (`sb3_plume tables --rtd3 runs/a.zip`):"
    evaluation["condition"] = {"mean_wind": [0.7071, -0.7071], "wind_turn": [60.0, 90.0]}
    assert table_lines(evaluation, "rtd3", "runs/a.zip")[0] == (
        "Table start and source in a mean wind (0.7071, -0.7071) m/s, turned by +90 deg at 60 s "
        "(`sb3_plume tables --rtd3 runs/a.zip`):")
