#!/usr/bin/env bash
# The main job on the embedded default sequence: installs what is missing, builds Release,
# encodes corpus/sequences/blobs into out/demo/blobs.mcs, decodes it back, and prints the
# report table.
#   scripts/demo.sh [FRAMES...]   # default: corpus/sequences/blobs
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build-release}
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMC_BUILD_TESTS=OFF >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)" --target mcenc mcdec mcinfo >/dev/null
INPUT=("${@:-corpus/sequences/blobs}")
mkdir -p out/demo
"$BUILD_DIR/tools/mcenc" "${INPUT[@]}" -o out/demo/blobs.mcs --report out/demo/report.json
"$BUILD_DIR/tools/mcdec" out/demo/blobs.mcs -o out/demo/decoded --format obj
echo "report: out/demo/report.json; decoded frames: out/demo/decoded/"
