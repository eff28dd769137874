"""Write the stage summaries of one or more `sb3_plume train` runs as one record: the command, the CPU, and per stage
the episodes, training success, search time and wall time.

    python research/scripts/training_record.py runs/RUN [runs/RUN2 ...] --out research/records/TOPIC/training_X.json

Runs given together are the parts of one recipe (e.g. a tracker and its --init-from fine-tune), in training order.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sb3_plume.experiments.provenance import cpu_name, train_command

KEYS = ("stage", "zeta", "episodes", "success_rate", "success_rate_last100", "mean_search_time_last100",
        "wall_seconds", "timesteps")


def run_record(folder: Path) -> dict:
    run = json.loads((folder / "run.json").read_text())
    stages = []
    for summary_path in sorted(folder.glob("stage*/summary.json")):
        summary = json.loads(summary_path.read_text())
        stages.append({key: summary.get(key) for key in KEYS})
    return {"command": train_command(run["settings"]), "stages": stages,
            "total_wall_seconds": round(sum(s["wall_seconds"] for s in stages), 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    parts = [run_record(folder) for folder in args.runs]
    record = {"cpu": cpu_name(), "parts": parts,
              "total_wall_seconds": round(sum(p["total_wall_seconds"] for p in parts), 1)}
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    print(f"wrote {args.out}: {record['total_wall_seconds'] / 60:.1f} min of training")


if __name__ == "__main__":
    main()
