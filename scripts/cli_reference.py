"""Write docs/cli.md: every ``sb3_plume`` sub-command's ``--help``, after the hand-written guide in its header.

    python scripts/cli_reference.py          # rewrites docs/cli.md (tests/test_cli_reference.py checks it is current)
"""

from __future__ import annotations

import io
import os
import sys
from contextlib import redirect_stdout
from pathlib import Path

DOC = Path(__file__).resolve().parent.parent / "docs" / "cli.md"
MARKER = "<!-- generated below by scripts/cli_reference.py: do not edit by hand -->"


def help_text(argv: list[str]) -> str:
    from sb3_plume.cli.main import build_parser

    os.environ["COLUMNS"] = "110"  # argparse wraps to the terminal: fixed, so the file is the same everywhere
    out = io.StringIO()
    with redirect_stdout(out):
        try:
            build_parser().parse_args([*argv, "--help"])
        except SystemExit:
            pass
    return out.getvalue().rstrip()


def reference() -> str:
    from sb3_plume.cli.main import COMMAND_MODULES

    parts = []
    for name in COMMAND_MODULES:
        if name == "zoo":  # rl-zoo3's own options: `python -m sb3_plume.zoo train --help`
            continue
        parts += [f"### sb3_plume {name}", "", "```text", help_text([name]), "```", ""]
        if name == "plot":
            for sub in ("curves", "trajectories"):
                parts += [f"#### sb3_plume plot {sub}", "", "```text", help_text([name, sub]), "```", ""]
    return "\n".join(parts)


def document() -> str:
    guide = DOC.read_text().split(MARKER)[0].rstrip()
    return f"{guide}\n\n{MARKER}\n\n{reference()}"


if __name__ == "__main__":
    DOC.write_text(document())
    print(f"wrote {DOC}", file=sys.stderr)
