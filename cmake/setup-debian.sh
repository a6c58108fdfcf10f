#!/usr/bin/env bash
# Installs every Debian 12 package servosim needs (now and for the planned
# rendering / manipulator work). Idempotent: packages already present are
# skipped, and apt is not touched at all when nothing is missing.
set -euo pipefail

packages=(
  cmake g++ make pkg-config git
  libeigen3-dev
  libbullet-dev libbullet-extras-dev
  libopencv-dev
  libassimp-dev
  libegl-dev libgl-dev libopengl-dev libgles-dev libgl1-mesa-dri libegl-mesa0
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev liburdfdom-dev libtinyxml-dev libconsole-bridge-dev libcli11-dev nlohmann-json3-dev
  libplplot-dev plplot-driver-cairo
  libopenmpi-dev openmpi-bin         # mpirun -n K servosim sweep (docs/sweeps.md)
  libvisp-vs-dev libvisp-robot-dev   # the reference the parity tests and benchmarks compare with
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
