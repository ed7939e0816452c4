#!/usr/bin/env bash
# Installs the Debian 12 packages quietstep needs to build, test and run.
# Idempotent: packages already present are skipped; prints what it installs.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build
  libeigen3-dev          # linear algebra, AutoDiff for derivative checks
  libmujoco-dev          # MuJoCo 2.2.2: simulation and robot model
  libqhull-dev           # required by MuJoCo's CMake config (include dir)
  libgl1-mesa-dev        # required by MuJoCo's CMake config (find_dependency(OpenGL))
  libyaml-cpp-dev        # configuration files
  libcli11-dev           # command line
  libgtest-dev libgmock-dev
  libbenchmark-dev       # Google Benchmark
  libegl-dev libgl-dev   # viz: headless off-screen rendering (EGL surfaceless); MuJoCo dlopens libEGL.so/libGL.so
  libegl-mesa0 libgl1-mesa-dri  # viz: Mesa's EGL vendor library and llvmpipe (software GL, no GPU needed)
  libglfw3-dev           # viz: `quietstep view` live window
  ffmpeg                 # viz: MP4 encoding of recorded runs (`quietstep run --video`)
  python3-matplotlib     # tools/plot_*.py: the experiment figures (run with /usr/bin/python3)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup-deps: done"
