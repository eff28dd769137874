#!/usr/bin/env bash
# Train the RecurrentTD3 recipe (research/configs/rtd3_recipe.yml) through the whole curriculum for one seed:
#   research/scripts/train_recipe.sh SEED [OUTPUT]          (default OUTPUT: runs/recipe_seed<SEED>)
# Stage budgets 1500 / 2000 / 2000 / 3000 episodes at zeta 2 / 3 / 4 / 5, the paper's 200-s training
# episodes throughout (400-s episodes in stage 4 did worse: docs/training.md). Rerun it to resume.
set -euo pipefail
cd "$(dirname "$0")/../.."
seed="$1"
out="${2:-runs/recipe_seed$seed}"
exec .venv/bin/sb3_plume train --algo rtd3 --config research/configs/rtd3_recipe.yml --stage all \
    --episodes 1500,2000,2000,3000 --seed "$seed" --output "$out" --checkpoint-every 500 \
    --eval-every 0 --eval-episodes 20 --no-progress --resume
