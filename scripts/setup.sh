#!/usr/bin/env bash
# Installs every Debian 12 package romopt needs (apt-get only, non-interactive, idempotent),
# then configures and builds the project into build/ (Release).
#   bash scripts/setup.sh            # install + build
#   BUILD_DIR=out bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev nlohmann-json3-dev
  coinor-libipopt-dev libnlopt-dev libnlopt-cxx-dev libceres-dev libsuitesparse-dev
  libopenblas0-serial  # BLAS/LAPACK for MUMPS and SuiteSparse (replaces generic ATLAS via alternatives)
  liburdfdom-dev libbullet-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin
  python3-matplotlib
  libdart-dev libdart-utils-urdf-dev  # robots: cross-engine dynamics check (tests/plugins/robots/cross_engine)
  libmujoco-dev  # sims/mujoco: the mujoco simulator plugin (plugins/sims/mujoco)
  libjs-three  # viewer: three.js, inlined into every result's viewer.html (core/romopt/viewer)
  chromium  # viewer: the headless browser of the viewer tests (tests/core/viewer)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#PACKAGES[@]} Debian packages present"
fi

BUILD_DIR="${BUILD_DIR:-build}"
JOBS="${JOBS:-$(nproc)}"
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-}
cmake --build "$BUILD_DIR" -j "$JOBS"
echo "setup: built into $BUILD_DIR (romopt: $BUILD_DIR/bin/romopt)"
