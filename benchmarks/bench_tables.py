"""Time ``sb3_plume tables`` with no arguments: Tables I-II regenerated from the shipped agents (target ≤ 15 min).

A script, not a test: ``python benchmarks/bench_tables.py``. It runs the command as a user would, in a
subprocess (one worker per core, the default), writing the tables to a temporary folder rather than over
``results/tables.md``, and reports the whole command's wall time and each row's (``wall_seconds`` of its
evaluation). Results go to ``results/benchmarks.md`` (section ``tables``).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # run as a plain script

from benchmarks.report import load_line, write_section  # noqa: E402

#: The target for the whole command (s).
TARGET_SECONDS = 15 * 60


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        out, data = Path(folder) / "tables.md", Path(folder) / "tables.json"
        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "sb3_plume.cli.main", "tables", "--out", str(out), "--json", str(data)],
                       check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        load_after = os.getloadavg()[0]
        runs = json.loads(data.read_text())["runs"]
    rows = [f"| {r['method']} | {r['zeta']:g} | skipped: {r['skipped']} | — |" if r.get("skipped") else
            f"| {r['method']} | {r['zeta']:g} | {r['successes']}/{r['episodes']} | {r['wall_seconds']:.0f} |"
            for r in runs]
    verdict = "met" if wall <= TARGET_SECONDS else "missed"
    body = "\n".join([
        "`sb3_plume tables` with no arguments (the paper's five methods, the learned ones from the shipped agents, "
        "ζ = 2 and 5, 100 trials each, trial seed 0, one worker per core), output to a temporary folder.", "",
        f"Whole command: **{wall / 60:.1f} min** (target ≤ {TARGET_SECONDS // 60} min: {verdict}).", "",
        "| method | ζ | success | evaluation wall (s) |", "|---|---|---|---|", *rows, "",
        load_line(load_before, load_after) + ".",
    ])
    print(body)
    if not args.no_write:
        write_section(name="tables", title="Tables I-II from the shipped agents", body=body,
                      command="python benchmarks/bench_tables.py")


if __name__ == "__main__":
    main()
