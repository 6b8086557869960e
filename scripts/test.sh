#!/usr/bin/env bash
# Builds meshcache and runs every test; exits non-zero on any failure.
#   scripts/test.sh            # installs missing packages, builds into build/, runs ctest
# Environment: BUILD_DIR (default build), JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMC_WERROR=ON
cmake --build "$BUILD_DIR" -j "$JOBS"
# The decoder (format + codec, mcdec, mcinfo) must build without the matcher and CGAL.
cmake -S . -B "$BUILD_DIR-decoder" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMC_WERROR=ON \
  -DMC_BUILD_MATCHER=OFF -DMC_BUILD_TESTS=OFF >/dev/null
cmake --build "$BUILD_DIR-decoder" -j "$JOBS" --target mcdec mcinfo
echo "decoder-only build (no matcher, no CGAL): ok"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS"
