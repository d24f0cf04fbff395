#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs the whole CTest suite.
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
ctest --test-dir build --output-on-failure -j "${ORTAMP_JOBS:-$(nproc)}"
# MuJoCo's GL loader picks EGL over OSMesa when libEGL is loaded: keep it out of the binaries.
for bin in build/ortamp build/python/ortamp/_core*.so; do
  if ldd "$bin" | grep -qi egl; then
    echo "error: $bin links libEGL; headless rendering would fail" >&2
    exit 1
  fi
done
# The Python module, as the README says to use it.
PYTHONPATH=build/python /usr/bin/python3 -c "import ortamp" ||
  { echo "error: PYTHONPATH=build/python /usr/bin/python3 -c 'import ortamp' failed" >&2; exit 1; }
echo "test.sh: all tests passed"
