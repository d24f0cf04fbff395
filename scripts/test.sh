#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole CTest suite.
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j "${ORTAMP_JOBS:-$(nproc)}"
# MuJoCo's GL loader picks EGL over OSMesa when libEGL is loaded: keep it out of the binary.
if ldd build/ortamp | grep -qi egl; then
  echo "error: build/ortamp links libEGL; headless rendering would fail" >&2
  exit 1
fi
echo "test.sh: all tests passed"
