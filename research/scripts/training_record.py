"""Write the stage summaries of one or more `sb3_plume train` runs as one record: the command, the CPU, and per stage
the episodes, training success, search time and wall time.

    python research/scripts/training_record.py runs/RUN [runs/RUN2 ...] --out research/records/TOPIC/training_X.json

Runs given together are the parts of one recipe (e.g. a tracker and its --init-from fine-tune), in training order. A
stage stopped before its end is read from its latest checkpoint (marked ``unfinished``).
"""

from __future__ import annotations

import argparse
import json
import pickle
from pathlib import Path

from sb3_plume.experiments.provenance import cpu_name, train_command

KEYS = ("stage", "zeta", "episodes", "success_rate", "success_rate_last100", "mean_search_time_last100",
        "wall_seconds", "timesteps")


def unfinished_stage(stage: Path) -> dict | None:
    """A stage stopped before its end, from its latest checkpoint's episode log (None without one)."""
    latest = stage / "checkpoints" / "latest.json"
    if not latest.is_file():
        return None
    with open(stage / "checkpoints" / json.loads(latest.read_text())["checkpoint"] / "state.pkl", "rb") as f:
        state = pickle.load(f)  # written by sb3_plume train's own checkpoints
    log = state["episodes_log"]
    found = [e for e in log[-100:] if e["success"]]
    return {"stage": state["stage"], "zeta": state["zeta"], "episodes": len(log), "unfinished": True,
            "success_rate": sum(e["success"] for e in log) / len(log), "success_rate_last100": len(found) / 100,
            "mean_search_time_last100": sum(e["time"] for e in found) / len(found) if found else None,
            "wall_seconds": state["wall_seconds"], "timesteps": sum(e["length"] for e in log)}


def run_record(folder: Path) -> dict:
    run = json.loads((folder / "run.json").read_text())
    stages = []
    for stage in sorted(folder.glob("stage*/")):
        if (stage / "summary.json").is_file():
            summary = json.loads((stage / "summary.json").read_text())
            stages.append({key: summary.get(key) for key in KEYS})
        elif (record := unfinished_stage(stage)) is not None:
            stages.append(record)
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
