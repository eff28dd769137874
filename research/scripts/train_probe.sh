#!/usr/bin/env bash
# Train one config of research/configs/ through the recipe's curriculum for one seed:
#   research/scripts/train_probe.sh NAME SEED [EXTRA sb3_plume train ARGS...]   (output: runs/NAME_seed<SEED>)
# The recipe's stage budgets (1500 / 2000 / 2000 / 3000 episodes at zeta 2 / 3 / 4 / 5), models kept
# every 500 episodes of a stage; rerun it to resume. Used for the probes of research/findings/rl_recipe.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
name="$1"; seed="$2"; shift 2
exec .venv/bin/sb3_plume train --algo rtd3 --config "research/configs/$name.yml" --stage all \
    --episodes 1500,2000,2000,3000 --seed "$seed" --output "runs/${name}_seed$seed" --checkpoint-every 500 \
    --snapshot-every 500 --eval-every 0 --eval-episodes 20 --no-progress --resume "$@"
