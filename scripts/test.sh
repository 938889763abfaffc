#!/usr/bin/env bash
# Installs what is missing, builds Release with warnings as errors, and runs the full test suite.
# STRATA_SANITIZE=ON builds with ASan+UBSan into build-asan/ instead.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${STRATA_SANITIZE:-OFF}" = "ON" ]; then
  export BUILD_DIR="${BUILD_DIR:-$root/build-asan}" BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}"
fi
"$root/scripts/setup.sh"
build_dir="${BUILD_DIR:-$root/build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${JOBS:-$(nproc)}" "$@"
