"""How long ``import sb3_plume`` takes, and that it loads neither torch nor SB3 (target ≤ 0.5 s).

    python benchmarks/bench_import.py

Runs ``python -X importtime -c "import sb3_plume"`` in fresh interpreters (median of 5) and records the
cumulative import time of ``sb3_plume`` and of the env construction, in ``results/benchmarks.md``.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.report import write_section  # noqa: E402

TARGET_S = 0.5
CHECK = ("import sys, time; t = time.perf_counter(); import gymnasium as gym, sb3_plume; "
         "env = gym.make('sb3_plume/PlumeTracking-v0'); env.reset(seed=0); "
         "print(time.perf_counter() - t, int('torch' in sys.modules), int('stable_baselines3' in sys.modules))")


def import_seconds() -> float:
    """Cumulative ``sb3_plume`` time from ``-X importtime`` (microseconds in its stderr)."""
    done = subprocess.run([sys.executable, "-X", "importtime", "-c", "import sb3_plume"], capture_output=True,
                          text=True, check=True)
    line = next(line for line in done.stderr.splitlines() if line.rstrip().endswith("| sb3_plume"))
    return int(line.split("|")[1]) / 1e6


def main() -> None:
    imports = [import_seconds() for _ in range(5)]
    runs = [subprocess.run([sys.executable, "-c", CHECK], capture_output=True, text=True, check=True).stdout.split()
            for _ in range(3)]
    make_s = float(np.median([float(r[0]) for r in runs]))
    heavy = any(r[1] == "1" or r[2] == "1" for r in runs)
    median = float(np.median(imports))
    body = (f"`import sb3_plume` (cumulative `-X importtime`, median of 5 fresh interpreters): {median:.2f} s "
            f"(min {min(imports):.2f}, max {max(imports):.2f}); target ≤ {TARGET_S} s "
            f"{'met' if median <= TARGET_S else 'NOT met'}.\n\n"
            f"`import sb3_plume` + `gym.make('sb3_plume/PlumeTracking-v0')` + `reset` (numba kernels from the cache): "
            f"{make_s:.2f} s; torch or Stable-Baselines3 imported: {'yes' if heavy else 'no'}.")
    print(body)
    write_section("import", "Import time", body)


if __name__ == "__main__":
    main()
