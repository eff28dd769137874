"""Average the actor over the last snapshots of a training stage (checkpoint averaging).

    python scripts/average_snapshots.py runs/NAME/stage4/snapshots --last 4 --out runs/NAME/stage4/model_averaged.zip

Takes the ``--last`` snapshots (``ep*.zip``, by episode count) of the folder — the stage's final ``model.zip``
counts as the newest when it is beside the folder and not the last snapshot again — and writes a model whose actor
is their mean
(``sb3_plume.experiments.weight_averaging``). The training runs need ``--snapshot-every``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import torch as th
from stable_baselines3.common.save_util import load_from_zip_file

from sb3_plume.experiments.weight_averaging import average_actor_snapshots


def same_policy(a: Path, b: Path) -> bool:
    """Whether two saved models hold the same policy tensors (a snapshot taken at the stage's last episode)."""
    first, second = (load_from_zip_file(p, device="cpu")[1]["policy"] for p in (a, b))
    return first.keys() == second.keys() and all(th.equal(first[n], second[n]) for n in first)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a stage's snapshots/ folder")
    parser.add_argument("--last", type=int, default=4, help="how many of the newest models to average (>= 2)")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()
    snapshots = sorted(args.folder.glob("ep*.zip"))
    final = args.folder.parent / "model.zip"
    if final.is_file() and not (snapshots and same_policy(snapshots[-1], final)):
        snapshots.append(final)
    if not 2 <= args.last <= len(snapshots):
        parser.error(f"--last {args.last}: the folder has {len(snapshots)} models, so 2 to {len(snapshots)}")
    chosen = snapshots[-args.last:]
    out = average_actor_snapshots(chosen, args.out)
    print(f"{out}: the mean actor of " + ", ".join(str(p) for p in chosen))
    return 0


if __name__ == "__main__":
    sys.exit(main())
