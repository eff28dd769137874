"""A damaged model is reported as one clean line, before any trial or progress bar starts."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from sb3_plume import pretrained
from sb3_plume.cli.main import main


def corrupt_models(folder: Path) -> dict[str, Path]:
    """A .zip that is no zip, an export whose manifest is no JSON, an export whose weights are no torch file."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "bad.zip").write_text("not a zip")
    manifest = folder / "bad_manifest"
    manifest.mkdir()
    (manifest / "manifest.json").write_text("{")
    (manifest / "policy.pt").write_text("not weights")
    weights = folder / "bad_weights"
    weights.mkdir()
    shutil.copy(pretrained.path("rtd3_plume") / "manifest.json", weights / "manifest.json")
    (weights / "policy.pt").write_text("not weights")
    return {"zip": folder / "bad.zip", "manifest": manifest, "weights": weights}


def assert_one_clean_error(err: str, command: str, model: Path) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # no progress bar before it, no traceback
    assert lines[0].startswith(f"sb3_plume {command}: error: model {str(model)!r} cannot be loaded as a rtd3 model: ")
    assert "error: Error:" not in lines[0] and "weights_only" not in lines[0] and "trial/s" not in err


@pytest.mark.parametrize("kind", ["zip", "manifest", "weights"])
def test_evaluate_validate_and_tables_refuse_a_damaged_model_in_one_line(tmp_path, capsys, kind):
    model = corrupt_models(tmp_path / "models")[kind]
    commands = {
        "evaluate": ["evaluate", "--method", "rtd3", "--model", str(model), "--episodes", "1", "--workers", "1"],
        "validate": ["validate", str(model), "--episodes", "1", "--zetas", "2", "--workers", "1",
                     "--out", str(tmp_path / "v.md")],
        "tables": ["tables", "--methods", "rtd3", "--rtd3", str(model), "--episodes", "1", "--zetas", "2",
                   "--workers", "1", "--out", str(tmp_path / "t.md"), "--json", str(tmp_path / "t.json")],
    }
    for command, argv in commands.items():
        assert main(argv) == 2, command
        assert_one_clean_error(capsys.readouterr().err, command, model)
    assert not any((tmp_path / name).exists() for name in ("v.md", "t.md", "t.json"))


def test_export_refuses_a_damaged_model_in_one_line(tmp_path, capsys):
    run = tmp_path / "run"
    (run / "stage1").mkdir(parents=True)
    (run / "run.json").write_text(json.dumps({"settings": {"algo": "rtd3", "stage": "1"}}))
    (run / "stage1" / "model.zip").write_text("not a zip")
    dagger = tmp_path / "dagger"
    dagger.mkdir()
    (dagger / "dagger.json").write_text("{}")
    (dagger / "model.zip").write_text("not a zip")
    for folder, model, extra in ((run, run / "stage1" / "model.zip", ["--stage", "1"]),
                                 (dagger, dagger / "model.zip", [])):
        assert main(["export", str(folder), "agent", "--out", str(tmp_path / "agent"), *extra]) == 2
        assert_one_clean_error(capsys.readouterr().err, "export", model)
        assert not (tmp_path / "agent").exists()
