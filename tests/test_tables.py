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
