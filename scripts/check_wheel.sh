#!/usr/bin/env bash
# First use from a wheel, as a new user meets it: build the wheel, install it into a fresh venv (CPU torch
# first), then train one stage of 2 episodes and evaluate the shipped agent from an empty folder.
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
"$work/venv/bin/sb3_plume" train --algo rtd3 --stage 1 --episodes 2 --output run --eval-episodes 0 --no-progress
test -f run/stage1/model.zip
"$work/venv/bin/sb3_plume" evaluate --method rtd3 --episodes 1 --max-steps 30 --workers 1 --no-progress
echo "wheel check passed"
