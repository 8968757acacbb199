#!/usr/bin/env bash
# Set up, then run the main job: match the generated demo pair (assets/) and report its accuracy.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/gmds demo "$@"
