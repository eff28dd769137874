"""``sb3_plume tables``: the paper's rows, extra rows and rows aggregated over seeds."""

from __future__ import annotations

import json
import subprocess
import sys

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
    assert method_models(args) == {"rtd3": "pretrained:rtd3_plume", "rtd3-residual": "pretrained:rtd3_residual_plume",
                                   "dagger": "pretrained:rtd3_dagger_plume", "td3": "pretrained:td3_plume",
                                   "rdpg": "pretrained:rdpg_plume"}
    names = [TableRun(m, 2.0, None).row_name for m in args.methods] + [row.label for row in extra_rows(args)]
    assert names == ["Moth-inspired", "Bayesian inference", "TD3", "RDPG", "Recurrent TD3", "Surge-cast", "Infotaxis",
                     METHOD_NAMES["rtd3-residual"], METHOD_NAMES["dagger"], TEACHER_LABEL]
    assert len(set(names)) == len(names)
    assert "RL residual on surge-cast" in METHOD_NAMES["rtd3-residual"] and "no RL" in METHOD_NAMES["dagger"]
    # --rtd3-residual PATH replaces that row's model only; a method left out has no model and no row.
    args = tables_args("--methods", "rtd3", "rtd3-residual", "--rtd3-residual", "runs/r/stage1/model.zip")
    assert method_models(args) == {"rtd3": "pretrained:rtd3_plume", "rtd3-residual": "runs/r/stage1/model.zip"}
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
    assert [(r["method"], r["model"]["model"]) for r in data] == [("rtd3", "pretrained:rtd3_plume"),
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
