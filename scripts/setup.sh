#!/usr/bin/env bash
# Set up the project on a fresh Debian machine with Python 3.11: a virtual environment in .venv
# with the package, the viewer and their test tools, and the Debian packages the viewer needs
# to render under a virtual display (Xvfb). Safe to run again; it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

# -- Debian packages for the Qt/VTK viewer: Xvfb for headless runs, and the two xcb libraries
# without which Qt aborts with a misleading "xcb-cursor0 is needed"; GNU OpenMP, numba's
# thread-safe threading layer (without it the solver runs its background work on the spot).
missing_debs=()
command -v Xvfb >/dev/null 2>&1 || missing_debs+=(xvfb)
for deb in libxcb-icccm4 libxcb-keysyms1 libgomp1; do
  dpkg-query -W -f='${Status}' "$deb" 2>/dev/null | grep -q "install ok installed" || missing_debs+=("$deb")
done
if [ ${#missing_debs[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null 2>&1; then
    SUDO=""
    [ "$(id -u)" -ne 0 ] && command -v sudo >/dev/null 2>&1 && SUDO=sudo
    echo "setup: installing Debian packages ${missing_debs[*]}" >&2
    $SUDO apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing_debs[@]}" >/dev/null
  else
    echo "setup: warning: cannot install ${missing_debs[*]} (no apt-get); the viewer needs them" >&2
  fi
fi

PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
stamp=.venv/.installed-$(sha1sum pyproject.toml | cut -c1-12)
if [ ! -f "$stamp" ]; then
  .venv/bin/python -m pip install --quiet --upgrade pip
  .venv/bin/python -m pip install --quiet -e ".[test,gui]"
  rm -f .venv/.installed-*
  touch "$stamp"
fi
