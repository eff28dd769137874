"""results/README.md indexes every results file exactly once (and names nothing that is not there)."""

import re
from pathlib import Path

RESULTS = Path(__file__).resolve().parent.parent / "results"


def test_every_results_file_is_indexed_once():
    listed = re.findall(r"^- `([^`]+)`", (RESULTS / "README.md").read_text(), flags=re.M)
    files = sorted(str(p.relative_to(RESULTS)) for p in RESULTS.rglob("*") if p.is_file() and p.name != "README.md")
    assert sorted(set(listed)) == sorted(listed), "listed twice: " + str({x for x in listed if listed.count(x) > 1})
    assert not set(files) - set(listed), f"not in results/README.md: {sorted(set(files) - set(listed))}"
    assert not set(listed) - set(files), f"listed but missing: {sorted(set(listed) - set(files))}"
