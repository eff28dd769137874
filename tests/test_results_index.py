"""results/README.md and research/records/README.md index every file of their folder exactly once (and name nothing
that is not there)."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("folder", ["results", "research/records"])
def test_every_results_file_is_indexed_once(folder):
    folder = ROOT / folder
    listed = re.findall(r"^- `([^`]+)`", (folder / "README.md").read_text(), flags=re.M)
    files = sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and p.name != "README.md")
    assert sorted(set(listed)) == sorted(listed), "listed twice: " + str({x for x in listed if listed.count(x) > 1})
    assert not set(files) - set(listed), f"not in {folder}/README.md: {sorted(set(files) - set(listed))}"
    assert not set(listed) - set(files), f"listed but missing: {sorted(set(listed) - set(files))}"
