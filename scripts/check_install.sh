#!/usr/bin/env bash
# Installs Strata into a temporary prefix and builds a tiny consumer project against it with
# find_package(Strata REQUIRED), proving the exported package works: core, factors, a dataset
# reader, the simulator, the LiDAR and the visual frontends (tests/install_consumer).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
cmake -S "$root/tests/install_consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" >/dev/null
cmake --build "$tmp/consumer" -j "${JOBS:-$(nproc)}" >/dev/null
"$tmp/consumer/consumer"
