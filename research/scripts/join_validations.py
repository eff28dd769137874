"""Join two ``sb3_plume validate`` runs of the same models into one, as if all their trials had been run at once.

    sb3_plume validate MODEL ... --episodes 300 --out FIRST.md                    # trials 0-299 of every cell
    sb3_plume validate MODEL ... --episodes 300 --first-trial 300 --out REST.md   # trials 300-599
    python research/scripts/join_validations.py FIRST.json REST.json --out ALL.md          # trials 0-599 (and ALL.json)

The second run must start where the first ends (``--first-trial`` = the first's trials per cell, the same trial
seed, cells and models); the joined file pairs with any other 600-trial run of the protocol in
``research/scripts/compare_validations.py``. A validation stopped half-way is thus completed later at the cost of the
missing trials only. Used in ``research/findings/rl_past_imitation.md``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from sb3_plume.experiments.validation import ValidationProtocol, join_validations, validation_markdown


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("first", type=Path, help="the JSON of the run with the first trials")
    parser.add_argument("rest", type=Path, help="the JSON of the run made with --first-trial")
    parser.add_argument("--out", type=Path, required=True, help="Markdown output (the JSON goes beside it)")
    args = parser.parse_args()
    joined = join_validations(json.loads(args.first.read_text()), json.loads(args.rest.read_text()))
    protocol = ValidationProtocol.from_record(joined["protocol"])
    commands = ("Commands: " + " and ".join(f"`{c}`" for c in joined["commands"])
                + ", joined by `python research/scripts/join_validations.py"
                + f" {args.first} {args.rest} --out {args.out}`")
    text = validation_markdown(joined["models"], protocol, commands, joined["chosen"])
    args.out.write_text(text)
    args.out.with_suffix(".json").write_text(json.dumps(joined, indent=1))
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
