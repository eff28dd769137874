"""docs/cli.md holds the current ``--help`` of every sub-command (regenerate: python scripts/cli_reference.py)."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_cli_reference_is_current():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import cli_reference
    finally:
        sys.path.remove(str(ROOT / "scripts"))
    assert cli_reference.DOC.read_text() == cli_reference.document(), "run: python scripts/cli_reference.py"
