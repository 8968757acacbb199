#!/usr/bin/env bash
# Set up, then run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# the architecture first: the core stays headless and every layer imports only the layers below it
.venv/bin/lint-imports --no-cache
exec .venv/bin/python -m pytest "$@"
