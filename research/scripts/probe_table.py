"""The ablation table of the learning probes.

``research/records/rl_recipe/learning_probes/*.json`` -> ``research/records/rl_recipe/learning_probes.md``.

    python research/scripts/probe_table.py

One row per probe name (the variant), values as mean over its seeds with the per-seed values in
brackets; the commands that made every file are listed under the table.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

PROBE_DIR = Path("research/records/rl_recipe/learning_probes")
TABLE = Path("research/records/rl_recipe/learning_probes.md")


def fmt(values: list, scale: float = 1.0, digits: int = 0) -> str:
    shown = ["—" if v is None else f"{v * scale:.{digits}f}" for v in values]
    known = [v * scale for v in values if v is not None]
    mean = f"{np.mean(known):.{digits}f}" if len(known) == len(values) else "—"
    return f"{mean} ({', '.join(shown)})"


def main() -> int:
    records = defaultdict(list)
    for path in sorted(PROBE_DIR.glob("*.json")):
        record = json.loads(path.read_text())
        records[record["name"]].append(record)
    lines = ["# Learning probes (ablation)", "",
             f"Written by `python research/scripts/probe_table.py` from `{PROBE_DIR}/*.json`; each file was written by "
             "`research/scripts/learning_probe.py` with the command listed below the table.", "",
             "Stage 1 of the curriculum (zeta = 2, 200-s training episodes, 10 % random warm-up) per seed; "
             "train success = last 100 training episodes (with exploration noise); episodes / wall to 50 % and "
             "80 % = when the rolling 100-episode training success first reached it (— = never); validation = "
             "deterministic policy, N trials per seed (column N) with random starts and random sources at zeta = 2, "
             "400 s, trial seeds 10000 + seed (not the Table protocol). Mean over seeds, per-seed values in "
             "brackets. Rows are comparable where N and the training code match: the rows with N = 100 "
             "were trained with the pre-search fix (episodes the zigzag already ended are skipped).", "",
             "| variant | seeds | episodes | wall (s) | train success % | episodes to 50 % | episodes to 80 % | "
             "wall to 80 % (s) | N | validation success % | validation mean time (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    commands = []
    for name, rows in records.items():
        rows.sort(key=lambda r: r["seed"])
        lines.append(
            f"| {name} | {', '.join(str(r['seed']) for r in rows)} | {rows[0]['episodes']} | "
            f"{fmt([r['wall_seconds'] for r in rows])} | {fmt([r['train_success_last100'] for r in rows], 100)} | "
            f"{fmt([r['episodes_to_50'] for r in rows])} | {fmt([r['episodes_to_80'] for r in rows])} | "
            f"{fmt([r['wall_to_80'] for r in rows])} | {rows[0]['validation']['episodes']} | "
            f"{fmt([r['validation']['success_rate'] for r in rows], 100)} | "
            f"{fmt([r['validation']['mean_search_time'] for r in rows])} |")
        commands += [f"python research/scripts/learning_probe.py {name} --config {PROBE_DIR}/configs/{name}.yml "
                     f"--seeds {' '.join(str(r['seed']) for r in rows)} --episodes {rows[0]['episodes']} "
                     f"--val-episodes {rows[0]['validation']['episodes']}"]
    lines += ["", f"Rerun a row (its resolved config is committed in `{PROBE_DIR}/configs/`):", ""]
    lines += [f"- `{c}`" for c in commands] + [""]
    TABLE.write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
