#!/usr/bin/env bash
# Sums the sizes of per-frame `draco_encoder` outputs (Debian package draco) for a folder of
# frames, the reference that `mcenc --intra` is measured against.
#   scripts/draco-reference.sh FOLDER [QP] [CL]     # prints: frames bytes
set -euo pipefail
dir=$1; qp=${2:-11}; cl=${3:-7}
command -v draco_encoder >/dev/null || { echo "draco_encoder not found (apt-get install draco)" >&2; exit 1; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
frames=0; bytes=0
for f in "$dir"/*.obj "$dir"/*.ply; do
  [ -e "$f" ] || continue
  draco_encoder -i "$f" -o "$tmp/out.drc" -qp "$qp" -cl "$cl" >/dev/null
  bytes=$((bytes + $(stat -c %s "$tmp/out.drc"))); frames=$((frames + 1))
done
echo "$frames $bytes"
