#!/usr/bin/env bash
# Installs every Debian 12 package that building, testing and running ORTAMP-Bench needs.
# Idempotent: when everything is present it only runs dpkg queries and exits in well under a second.
# Every package here is used: libgmock-dev by the tests' matchers, liburdfdom-dev by the robot
# description; nothing is installed "just in case" (libfmt-dev was, and is no longer).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config clang-format
  libmujoco-dev libqhull-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev
  ompl-demos
  liburdfdom-dev
  libosmesa6-dev
  libopencv-dev
  libceres-dev libeigen3-dev
  libtorch-dev libopenblas0-pthread
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  python3-matplotlib sqlite3
  pybind11-dev python3-dev python3-numpy
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
