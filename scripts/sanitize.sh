#!/usr/bin/env bash
# Builds the project with AddressSanitizer + UndefinedBehaviorSanitizer (LIDARAD_SANITIZE=ON) in
# its own folder and runs the unit tests under it; any sanitizer report fails the run
# (docs/safety.md, "Sanitizer build"). The default leaves out LibTorch: the model library, the
# program and the suites that need them (apps, model, python, safety) take most of an hour to
# build instrumented here; MODEL=ON builds and runs everything.
#   scripts/sanitize.sh                 build-asan: core_tests, cosim_tests, networks_tests
#   BUILD_DIR=dir JOBS=n FILTER=glob    other folder / parallel jobs / --gtest_filter
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}
MODEL=${MODEL:-OFF}
CXX_COMPILER=${CXX_COMPILER:-$(command -v clang++ || command -v g++)}
start=$(date +%s)
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX_COMPILER" \
  -DLIDARAD_SANITIZE=ON -DLIDARAD_BUILD_MODEL="$MODEL" -DLIDARAD_BUILD_PYTHON=OFF -DLIDARAD_BUILD_BENCH=OFF \
  -DLIDARAD_BUILD_TESTS=ON > /dev/null
suites=(core_tests cosim_tests networks_tests)
if [ "$MODEL" = ON ]; then
  cmake --build "$BUILD_DIR" -j "$JOBS"
else
  cmake --build "$BUILD_DIR" -j "$JOBS" --target "${suites[@]}"
fi
built=$(date +%s)
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
# leaks count as findings (third-party ones listed in cmake/lsan.supp); the first report aborts
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/cmake/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
if [ "$MODEL" = ON ]; then
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${TEST_JOBS:-2}"
else
  for s in "${suites[@]}"; do
    "$BUILD_DIR/tests/$s" ${FILTER:+--gtest_filter="$FILTER"}
  done
fi
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s ($BUILD_DIR)"
