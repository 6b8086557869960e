#!/usr/bin/env bash
# Installs the Debian 12 packages meshcache builds and tests with, when any is missing.
# Idempotent: with everything present it only checks and returns. Needs root or sudo.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libzstd-dev            # format/: chunk payload compression
  libdraco-dev draco     # keyframes; draco_encoder for the reference sizes
  libtinygltf-dev nlohmann-json3-dev  # glTF/GLB reading and writing, JSON
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libnanoflann-dev  # matcher/
  libtbb-dev             # OpenVDB's thread pool (corpus generator)
  libcli11-dev           # command-line flags of the tools
  libopenvdb-dev         # corpus/: iso-surface extraction (volumeToMesh) for mccorpus
  libgtest-dev           # tests
  clang libclang-rt-14-dev  # libFuzzer target (optional build)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
