#!/usr/bin/env bash
# Train the RecurrentTD3 recipe (zoo_configs/rtd3_recipe.yml) through the whole curriculum for one seed:
#   scripts/train_recipe.sh SEED [OUTPUT]          (default OUTPUT: runs/recipe_seed<SEED>)
# Stages 1-3: 1500 / 2000 / 2000 episodes at zeta 2 / 3 / 4 with the paper's 200-s training episodes;
# stage 4: 3000 episodes at zeta 5 with 400-s episodes, the evaluation's time limit (docs/training.md).
# Rerun it to resume.
set -euo pipefail
cd "$(dirname "$0")/.."
seed="$1"
out="${2:-runs/recipe_seed$seed}"
common=(--algo rtd3 --config zoo_configs/rtd3_recipe.yml --episodes 1500,2000,2000,3000 --seed "$seed"
        --output "$out" --checkpoint-every 500 --eval-every 0 --eval-episodes 20 --no-progress --resume)
for stage in 1 2 3; do
    .venv/bin/sb3_plume train --stage "$stage" "${common[@]}"
done
exec .venv/bin/sb3_plume train --stage 4 "${common[@]}" --env-kwarg max_episode_seconds=400
