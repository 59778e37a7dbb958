#!/usr/bin/env bash
# Installs the Debian packages Skygraph needs, only those that are missing.
# Usage: bash scripts/install_deps.sh [--fuzz]   (as root, or with sudo available)
#   --fuzz  also the optional group of the fuzz build (scripts/fuzz_build.sh,
#           docs/robustness.md): clang-14 and its sanitizer/libFuzzer runtimes.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libceres-dev libeigen3-dev libpcl-dev
  libgoogle-glog-dev libgflags-dev libgtest-dev libgmock-dev libbenchmark-dev
  zlib1g-dev liblzf-dev rtklib
  nlohmann-json3-dev
  # skygraph_import (issue 14): ROS 1 bags read with rosbag_storage and the
  # sensor_msgs types; the tests write bags with Debian's python3-rosbag.
  librosbag-storage-dev libroscpp-core-dev libsensor-msgs-dev
  python3-rosbag python3-genpy python3-sensor-msgs python3-nav-msgs python3-geometry-msgs
)
FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev)
if [ "${1:-}" = "--fuzz" ]; then
  PACKAGES=("${FUZZ_PACKAGES[@]}")
elif [ $# -gt 0 ]; then
  echo "usage: bash scripts/install_deps.sh [--fuzz]" >&2
  exit 2
fi
missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
