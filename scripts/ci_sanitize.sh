#!/usr/bin/env bash
# CI's sanitizer part (.ci/run runs it after the Release suite; STRATA_CI_SANITIZE=0 skips it):
#  1. build: build-asan/, clang-14, ASan + UBSan, build type Sanitize (-O1, line tables only:
#     cmake/StrataOptions.cmake; the test files with ASan alone, the programs' own files at -O0:
#     tests/ and examples/CMakeLists.txt), the libraries instrumented for libFuzzer so that the same build
#     runs the tests and the fuzz targets; no benchmarks (the examples stay: the tests run them).
#     -Werror is the Release build's check (GCC): clang's extra warnings are not errors here.
#  2. tests: the suite without the cases labelled sanitizer_slow (the large replays, minutes under
#     ASan; the Release suite runs them), each case stopped, and failed, after 1200 s (on a quiet
#     machine the longest takes ~80 s; at load 10 here vio_tracks took 680 s).
#  3. fuzz: every fuzz target replays its seeds (blocking: deterministic inputs, like the tests/fuzz
#     regression cases the suite ran in 2.), then explores for 30 s. A crash found in those 30 s is
#     reported (fuzz-runs/findings.txt, the command that reproduces it) but does not fail CI: it is
#     a random path, as likely in code the change never touched, and a red CI blocks every landing;
#     fix it and add its input to tests/fuzz, which makes it blocking from then on. A target that
#     cannot run fails CI. The stage is stopped, and fails, after 15 min (it needs about 5).
# Each part prints its wall and CPU time (scripts/timed.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/timed.sh
export BUILD_DIR="$PWD/build-asan"
# Reports name file:line through llvm-symbolizer (llvm-14); UBSan prints the stack too.
if [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-/usr/lib/llvm-14/bin/llvm-symbolizer}"
fi
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"

timed "sanitizer build" 0 env BUILD_TYPE=Sanitize STRATA_SANITIZE=ON STRATA_FUZZ=ON CC=clang-14 CXX=clang++-14 \
  STRATA_BUILD_BENCHMARKS=OFF STRATA_WERROR=OFF scripts/setup.sh
timed "sanitizer tests" 0 ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${JOBS:-$(nproc)}" \
  -LE sanitizer_slow --timeout 1200
timed "fuzz targets (seeds replayed, 30 s each)" 900 env FUZZ_SKIP_BUILD=1 FUZZ_FINDINGS=report scripts/fuzz.sh 30
