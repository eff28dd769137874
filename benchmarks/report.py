"""Write one benchmark's results into its own section of ``results/benchmarks.md``.

Each benchmark owns the text between ``<!-- begin NAME -->`` and ``<!-- end NAME -->``; rerunning it
replaces only that section, so several benchmarks share the file without overwriting each other.
"""

from __future__ import annotations

import platform
import re
import sys
from datetime import date
from pathlib import Path

RESULTS = Path(__file__).resolve().parent.parent / "results" / "benchmarks.md"
HEADER = "# Benchmarks\n\nEach section is written by the benchmark script it names; rerun the command to refresh it.\n"


def load_line(before: float, after: float) -> str:
    """``1-minute load average before / after: B / A on N cores`` (no final stop: callers add their note)."""
    import os

    return f"1-minute load average before / after: {before:.2f} / {after:.2f} on {os.cpu_count()} cores"


def machine_line() -> str:
    import numpy as np

    parts = [f"Python {platform.python_version()}", f"NumPy {np.__version__}", platform.machine()]
    try:
        import torch

        parts.append(f"torch {torch.__version__}")
    except ImportError:
        pass
    return f"{date.today().isoformat()}, " + ", ".join(parts)


def write_section(name: str, title: str, body: str, command: str | None = None) -> None:
    """Replace (or append) section ``name`` of the results file."""
    command = command or "python " + " ".join(sys.argv)
    section = (
        f"<!-- begin {name} -->\n## {title}\n\nCommand: `{command}`  \nMachine: {machine_line()}\n\n"
        f"{body.strip()}\n<!-- end {name} -->\n"
    )
    text = RESULTS.read_text() if RESULTS.exists() else HEADER
    pattern = re.compile(rf"<!-- begin {re.escape(name)} -->.*?<!-- end {re.escape(name)} -->\n", re.S)
    text = pattern.sub(lambda _: section, text) if pattern.search(text) else text.rstrip("\n") + "\n\n" + section
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(text)
