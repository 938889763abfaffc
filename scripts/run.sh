#!/usr/bin/env bash
# Installs what is missing, builds Release, and runs the main demo on the bundled data: the
# sphere2500 pose graph optimised with Levenberg-Marquardt.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/setup.sh"
build_dir="${BUILD_DIR:-$root/build}"
data="$root/../shared/data/pose_graphs/sphere2500.g2o"
if [ ! -f "$data" ]; then
  echo "error: demo data not found, $data (the shared data folder must sit beside the repository)" >&2
  exit 2
fi
"$build_dir/bin/pose_graph" "$data" --solver lm --output "$build_dir/sphere2500_optimized.g2o" "$@"
