#!/usr/bin/env bash
# Set up, then run the main job: the interactive viewer on the generated demo pair (assets/).
# Extra arguments go to run_app.py (see `python run_app.py --help`). Without a display (a
# headless machine) it runs the demo once under Xvfb and writes a screenshot instead.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export QT_API=pyside6
if [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; then
  exec .venv/bin/python run_app.py "$@"
fi
if [ $# -eq 0 ]; then
  set -- --run --screenshot assets/demo_viewer.png --quit-when-done
  echo "run_main: no display; matching the demo pair under Xvfb, screenshot -> assets/demo_viewer.png" >&2
fi
exec xvfb-run -a -s "-screen 0 1600x1000x24" .venv/bin/python run_app.py "$@"
