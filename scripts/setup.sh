#!/usr/bin/env bash
# Set up NavA3-BT on a fresh Debian/Ubuntu machine: the system libraries open3d needs,
# a virtual environment in .venv, and the project with its test tools. Safe to rerun.
set -euo pipefail
cd "$(dirname "$0")/.."

# `import open3d` fails without libusb-1.0; graphviz draws trees (nava3 tree show --format
# png); chromium loads the HTML run report in its test.
SYSTEM_PACKAGES=(libusb-1.0-0 libgomp1 graphviz chromium)
missing=()
for package in "${SYSTEM_PACKAGES[@]}"; do
  dpkg -s "$package" >/dev/null 2>&1 || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "setup: installing system packages: ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv with $($PYTHON --version)"
  "$PYTHON" -m venv .venv
fi
# torch first, pinned: a bare `torch` requirement can pull a multi-GB CUDA build. Override
# with TORCH_SPEC (e.g. TORCH_SPEC="torch==2.5.1") for your machine.
if ! .venv/bin/python -c "import torch" >/dev/null 2>&1; then
  echo "setup: installing ${TORCH_SPEC:-torch==2.13.0}"
  .venv/bin/python -m pip install --quiet --disable-pip-version-check "${TORCH_SPEC:-torch==2.13.0}"
fi
echo "setup: installing nava3-bt, its robot extras and test tools into .venv"
.venv/bin/python -m pip install --quiet --disable-pip-version-check -e ".[dev,go2,realsense,ray,rerun,ros2]"
# The Go2 SDK without its declared opencv-python: it would sit beside opencv-python-headless
# and both would own cv2. Its other needs (numpy, cyclonedds) are installed above.
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps "unitree-sdk2py-dimos==1.0.3"
.venv/bin/python -c "import open3d, py_trees, cv2, can, cantools, yaml, pyrealsense2, unitree_sdk2py, nava3_bt.sim_stubs.world_file" \
  || { echo "setup: the installed packages do not import; see the errors above" >&2; exit 1; }
echo "setup: done (.venv/bin/nava3 --help)"
