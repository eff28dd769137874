"""Every number of the README's results table is in the results file its row links to (results/ or
research/records/), as written or rounded to the README's digits."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?![\w.]*\w)")
RECORD_FOLDERS = ("results/", "research/records/")


def results_rows(readme: str) -> list[tuple[str, list[str], str]]:
    """(label, value cells, linked file) of every row of the README tables whose last column is ``record``."""
    rows, in_table = [], False
    for line in readme.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")] if line.startswith("|") else None
        if cells is None:
            in_table = False
        elif cells[-1] == "record":
            in_table = True
        elif in_table and not set(cells[0]) <= set("-: "):
            link = re.search(r"\]\(([^)]+)\)", cells[-1])
            rows.append((cells[0], cells[1:-1], link.group(1) if link else ""))
    return rows


def unmatched(values: list[str], record: str) -> list[str]:
    """The numbers of ``values`` that no number of ``record`` gives when rounded to as many digits."""
    found = [float(n) for n in NUMBER.findall(record)]
    missing = []
    for number in NUMBER.findall(" ".join(values)):
        digits = len(number.split(".")[1]) if "." in number else 0
        if not any(abs(f - float(number)) <= 0.5 * 10 ** -digits + 1e-9 for f in found):
            missing.append(number)
    return missing


def test_every_readme_results_number_is_in_its_record():
    rows = results_rows((ROOT / "README.md").read_text())
    assert len(rows) >= 10, "the README's results table (last column: record) was not found"
    for label, values, target in rows:
        assert target.startswith(RECORD_FOLDERS), f"{label}: links {target!r}, not a file of {RECORD_FOLDERS}"
        record = (ROOT / target).read_text()
        assert unmatched(values, record) == [], f"{label}: not in {target}"


def test_a_number_that_is_not_in_the_record_is_found():
    record = "| Moth | 99/100 | 143.13 | 47.72 |\n| Mean of 6 | 99.3 ± 1.5 (91.0 s) |"
    assert unmatched(["99, 143 s", "99.3 ± 1.5, 91 s"], record) == []
    assert unmatched(["98, 143 s", "99.4 ± 1.5, 92 s"], record) == ["98", "99.4", "92"]
    readme = "| method | ζ = 2 | record |\n|---|---|---|\n| Moth | 99, 143 s | [t](results/tables.md) |\n\nprose | x |"
    assert results_rows(readme) == [("Moth", ["99, 143 s"], "results/tables.md")]
