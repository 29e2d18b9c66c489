#!/usr/bin/env bash
# Installs lidarad's Debian 12 packages (idempotent; needs root only when something is missing),
# then configures and builds the project in build/ (Release).
#   scripts/setup.sh            install + build
#   BUILD_DIR=dir JOBS=n ...    other build folder / parallel jobs
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  sumo sumo-tools
  libode-dev libeigen3-dev libopencv-dev libtinyxml2-dev
  libtorch-dev libopenblas0-pthread libdnnl-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-matplotlib python3-pandas
  python-osmnx-doc bzip2  # real OSM test nets (tests/data/MANIFEST.md)
  python3-dev pybind11-dev python3-pybind11
  python3-yaml openmpi-bin  # the experiment layer (analysis/): experiment files, mpirun
  xvfb  # a virtual display for the test of the live view (sumo-gui)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: these Debian packages are missing: ${missing[*]}" >&2
    echo "setup: run this script as root (sudo scripts/setup.sh) to install them" >&2
    exit 1
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all Debian packages present"
fi

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD_DIR" -j "$JOBS"
echo "setup: built $BUILD_DIR/apps/lidarad"
