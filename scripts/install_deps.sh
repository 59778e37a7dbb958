#!/usr/bin/env bash
# Installs the Debian packages Skygraph needs, only those that are missing.
# Usage: bash scripts/install_deps.sh   (as root, or with sudo available)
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
  # skygraph_sweep (issue 12): its parallel engine runs GNU parallel; its
  # Slurm test starts munged, slurmctld and slurmd on localhost (their
  # packaged services stay off without /etc/slurm/slurm.conf).
  parallel slurm-wlm munge
)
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
