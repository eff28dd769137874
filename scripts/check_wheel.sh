#!/usr/bin/env bash
# First use from a wheel, as a new user meets it: build the wheel, install it into a fresh venv (CPU torch
# first), then, from an empty folder, run every user-facing command on tiny budgets: train (2 episodes),
# dagger (one short round of the shipped imitation recipe, its config found inside the package), validate,
# export, and evaluate each shipped agent.
set -euo pipefail
cd "$(dirname "$0")/.."
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
.venv/bin/python -m pip wheel -q --no-deps -w "$work/dist" .
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install -q --upgrade pip
"$work/venv/bin/python" -m pip install -q "torch==2.13.0" || \
    "$work/venv/bin/python" -m pip install -q torch --index-url https://download.pytorch.org/whl/cpu
"$work/venv/bin/python" -m pip install -q "$work"/dist/*.whl
mkdir "$work/empty" && cd "$work/empty"
cli="$work/venv/bin/sb3_plume"
"$cli" train --algo rtd3 --stage 1 --episodes 2 --output run --eval-episodes 0 --no-progress
test -f run/stage1/model.zip
"$cli" dagger --out dagger --iterations 0 --episodes 2 --steps 2 --batch-size 2 --max-episode-seconds 60
test -f dagger/model.zip && grep -q '"command": "sb3_plume dagger' dagger/dagger.json
"$cli" validate run/stage1/model.zip --episodes 2 --zetas 2 --workers 1  # --out: its default, ./validation.md
grep -q 'Chosen' validation.md
"$cli" export run my_agent --stage 1
"$cli" export dagger my_dagger_agent
"$cli" evaluate --method rtd3 --model my_agent --episodes 1 --max-steps 30 --workers 1 --no-progress
"$cli" evaluate --method dagger --model my_dagger_agent --episodes 1 --max-steps 30 --workers 1 --no-progress
for method in rtd3 rtd3-residual dagger td3 rdpg; do  # each shipped agent, as its method's default
    "$cli" evaluate --method "$method" --episodes 1 --max-steps 30 --workers 1 --no-progress
done
echo "wheel check passed"
