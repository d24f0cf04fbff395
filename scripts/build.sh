#!/usr/bin/env bash
# Configures and builds the release preset into build/ (shared by test.sh and reproduce.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${ORTAMP_JOBS:-$(nproc)}"
if [ ! -f build/build.ninja ]; then
  cmake --preset release >/dev/null
fi
cmake --build build -j "$jobs"
