#!/usr/bin/env bash
# One-time set-up of a fresh machine: system packages, then a .venv in the repo with the
# project installed (editable) and its dev extras. Safe to rerun.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"

need_apt=()
for pkg in libusb-1.0-0 libgomp1 libgl1 libegl1 ffmpeg; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt+=("$pkg")
done
if [ ${#need_apt[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${need_apt[@]}"
fi

PY="${PYTHON:-}"
if [ -z "$PY" ]; then
  for cand in python3.11 python3.12 python3; do
    if command -v "$cand" >/dev/null 2>&1; then PY="$cand"; break; fi
  done
fi
[ -x .venv/bin/python ] || "$PY" -m venv .venv
# No pip cache: the CUDA build of torch alone is ~3 GB of wheels that a cache would keep twice on disk.
export PIP_NO_CACHE_DIR=1
.venv/bin/python -m pip install -q --upgrade pip "setuptools>=77" wheel
if ! .venv/bin/python -c "import kitti_affordance, torch, open3d, cv2, pytest, hypothesis, nbclient" >/dev/null 2>&1 \
   || [ pyproject.toml -nt .venv/.installed ]; then
  .venv/bin/python -m pip install -q -e ".[dev]"
  touch .venv/.installed
fi
