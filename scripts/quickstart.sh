#!/usr/bin/env bash
# Set up .venv (CPU torch) and run the main job on shipped defaults: the paper's four-stage curriculum
# for recurrent TD3 (zeta = 2, 3, 4, 5), written to runs/rtd3. Extra arguments go to `sb3_plume train`
# (e.g. --episodes 200 for a short run); rerun with --resume after an interruption.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
exec .venv/bin/sb3_plume train --algo rtd3 --stage all --output runs/rtd3 "$@"
