"""scripts/quickstart.sh names its own two run folders: an --output would point both parts at one, so it is
refused before anything is installed or trained."""

import subprocess
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "quickstart.sh"


@pytest.mark.parametrize("args", [["--output", "runs/x"], ["--seed", "7", "--output=runs/x"]])
def test_quickstart_refuses_an_output_folder(args):
    done = subprocess.run(["bash", str(SCRIPT), *args], capture_output=True, text=True, timeout=30)
    assert done.returncode == 2
    assert "--output is not accepted" in done.stderr
    assert "runs/quickstart/tracker" in done.stderr
