#!/usr/bin/env bash
# Builds everything (libraries, program, model, Python module, every test suite) with
# AddressSanitizer + UndefinedBehaviorSanitizer (LIDARAD_SANITIZE=ON) in its own folder and runs
# the whole ctest under it; any sanitizer report fails the run (docs/safety.md, "Sanitizer build").
# The Python tests run the instrumented module in Debian's python3 with the ASan runtime preloaded.
#   scripts/sanitize.sh                 build-asan, everything
#   FUZZ=ON                             the same build with libFuzzer's coverage and the fuzz/
#                                       harnesses too (clang; one build for both: BUILD_DIR=build-fuzz)
#   MODEL=OFF                           leave out LibTorch: core, cosim, networks and safety suites
#   BUILD_DIR=dir JOBS=n TEST_JOBS=n CTEST_ARGS="-R ..."   folder / build jobs / test jobs / ctest selection
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}
MODEL=${MODEL:-ON}
FUZZ=${FUZZ:-OFF}
CXX_COMPILER=${CXX_COMPILER:-$(command -v clang++ || command -v g++)}
start=$(date +%s)
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX_COMPILER" \
  -DLIDARAD_SANITIZE=ON -DLIDARAD_FUZZ="$FUZZ" -DLIDARAD_BUILD_MODEL="$MODEL" -DLIDARAD_BUILD_PYTHON="$MODEL" \
  -DLIDARAD_BUILD_BENCH=OFF -DLIDARAD_BUILD_TESTS=ON > /dev/null
cmake --build "$BUILD_DIR" -j "$JOBS"
built=$(date +%s)
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
# leaks count as findings (third-party ones listed in cmake/lsan.supp); the first report aborts
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/cmake/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# shellcheck disable=SC2086
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${TEST_JOBS:-2}" ${CTEST_ARGS:-}
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s ($BUILD_DIR)"
