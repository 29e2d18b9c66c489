#!/usr/bin/env bash
# The test command (README, .ci/run): set up (install packages, build), then run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "${TEST_JOBS:-2}"
