#!/usr/bin/env bash
# Set up .venv (CPU torch) and run the main job on shipped defaults: the best pure-RL recipe for recurrent TD3
# (zoo_configs/rtd3_asymmetric_position.yml: the four-stage curriculum zeta = 2, 3, 4, 5, 8,500 episodes, an
# asymmetric critic, a curriculum that keeps its replay buffer, the robot's position observed, random sources),
# written to runs/quickstart, then its Table-protocol results beside the shipped agents (runs/quickstart/tables.md).
# Extra arguments go to `sb3_plume train`: e.g. --config zoo_configs/rtd3.yml for the paper's own settings (4 x 10K
# episodes, hours), --episodes 200 for a short run, --resume after an interruption.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
out=runs/quickstart
start=$(date +%s)
.venv/bin/sb3_plume train --algo rtd3 --config zoo_configs/rtd3_asymmetric_position.yml --stage all --output "$out" \
    --eval-every 0 --eval-episodes 20 --no-progress "$@"
echo "training took $(( ($(date +%s) - start) / 60 )) min"
.venv/bin/sb3_plume tables --methods rtd3 dagger --extra "This run (quick start)=rtd3:$out/stage4/model.zip" \
    --seed 1 --out "$out/tables.md" --json "$out/tables.json" 2>/dev/null | sed -n '/^## Table/,$p'
echo "total $(( ($(date +%s) - start) / 60 )) min; the shipped agents' full tables: results/tables.md"
