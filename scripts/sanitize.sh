#!/usr/bin/env bash
# Builds the project with AddressSanitizer + UndefinedBehaviorSanitizer (LIDARAD_SANITIZE=ON) in
# its own folder and runs the unit tests under it; any sanitizer report fails the run
# (docs/safety.md, "Sanitizer build"). Without LibTorch by default (the model library and its
# tests take most of an hour to build instrumented here); MODEL=ON includes them.
#   scripts/sanitize.sh                 build-asan, every test suite that was built
#   BUILD_DIR=dir JOBS=n TESTS=regex    other folder / parallel jobs / ctest -R filter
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
cmake --build "$BUILD_DIR" -j "$JOBS"
built=$(date +%s)
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
# leaks count as findings; abort on the first report so ctest sees it
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${TEST_JOBS:-2}" ${TESTS:+-R "$TESTS"}
echo "sanitize: build $((built - start)) s, tests $(( $(date +%s) - built )) s ($BUILD_DIR)"
