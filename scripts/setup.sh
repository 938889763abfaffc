#!/usr/bin/env bash
# Shared set-up for run.sh and test.sh: install what is missing (Debian 12, as root), then configure
# and build. Idempotent: a second run installs nothing and rebuilds only what changed.
# Environment: BUILD_DIR (default build), BUILD_TYPE (Release), STRATA_SANITIZE (OFF|ON),
# STRATA_FUZZ (OFF|ON: the fuzz targets too, needs CC=clang-14 CXX=clang++-14),
# STRATA_BUILD_BENCHMARKS (ON), STRATA_WERROR (ON), JOBS (number of cores).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
build_type="${BUILD_TYPE:-Release}"
sanitize="${STRATA_SANITIZE:-OFF}"
jobs="${JOBS:-$(nproc)}"

packages=(build-essential cmake pkg-config libeigen3-dev libsuitesparse-dev libopenblas0-serial
  libceres-dev libopencv-dev libpcl-dev catch2 libbenchmark-dev libyaml-cpp-dev
  libcli11-dev nlohmann-json3-dev zlib1g-dev jq clang-14 libclang-rt-14-dev llvm-14)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "error: missing packages ${missing[*]}; run as root or install them with apt-get" >&2
    exit 2
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y --no-install-recommends "${missing[@]}" >&2
fi

# CHOLMOD's speed is its BLAS: prefer single-threaded OpenBLAS (one core per robot, and ATLAS or
# the reference BLAS are much slower) when it is installed and we may change the system choice.
if [ "$(id -u)" -eq 0 ]; then
  for lib in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
    alt="/usr/lib/x86_64-linux-gnu/openblas-serial/$lib"
    name="$lib-x86_64-linux-gnu"
    if [ -e "$alt" ] && [ "$(readlink -f "/usr/lib/x86_64-linux-gnu/$lib")" != "$(readlink -f "$alt")" ]; then
      update-alternatives --set "$name" "$alt" >&2
    fi
  done
fi

cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DSTRATA_SANITIZE="$sanitize" \
  -DSTRATA_FUZZ="${STRATA_FUZZ:-OFF}" -DSTRATA_BUILD_BENCHMARKS="${STRATA_BUILD_BENCHMARKS:-ON}" \
  -DSTRATA_WERROR="${STRATA_WERROR:-ON}" >/dev/null
cmake --build "$build_dir" -j "$jobs" >&2
