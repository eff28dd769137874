#!/usr/bin/env bash
# Set up .venv (CPU torch) and run the linter and the default test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
.venv/bin/ruff check .
.venv/bin/python -m pytest -q
