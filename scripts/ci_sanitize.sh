#!/usr/bin/env bash
# The test suite under ASan + UBSan (clang-14, build-asan/, without the benchmarks; tests labelled
# sanitizer_slow left out), then every fuzz target for 30 s on its corpus, built in the same
# build-asan/ (the libraries are instrumented for libFuzzer there). `STRATA_CI_SANITIZE=1 .ci/run`
# runs it after the normal CI steps.
set -euo pipefail
cd "$(dirname "$0")/.."
t=$SECONDS
# -Werror is the Release build's check (GCC); clang's extra warnings are not errors here.
env STRATA_SANITIZE=ON STRATA_FUZZ=ON CC=clang-14 CXX=clang++-14 STRATA_BUILD_BENCHMARKS=OFF \
  STRATA_WERROR=OFF scripts/test.sh -LE sanitizer_slow
echo "ci_sanitize: sanitizer build + tests: $((SECONDS - t)) s" >&2
t=$SECONDS
env BUILD_DIR=build-asan scripts/fuzz.sh 30
echo "ci_sanitize: fuzz targets, 30 s each: $((SECONDS - t)) s" >&2
