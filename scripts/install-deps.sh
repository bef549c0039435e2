#!/usr/bin/env bash
# Installs, from Debian 12's packages, everything fdbench needs to build, test and run its
# main job. Idempotent: it calls apt-get update and apt-get install only when a package is
# missing. Run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libmujoco-dev libosmesa6-dev libglu1-mesa-dev
  libeigen3-dev nlohmann-json3-dev libopenblas-dev
  libopencv-dev ffmpeg libavcodec-dev libavformat-dev libavutil-dev
  gnuplot-nox chromium
  libgtest-dev libgmock-dev libbenchmark-dev
  libhdf5-dev libopenmpi-dev openmpi-bin libbullet-dev
  python3 python3-numpy python3-h5py python3-dev pybind11-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
