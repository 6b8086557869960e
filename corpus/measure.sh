#!/usr/bin/env bash
# Measures the numbers in corpus/README.md: generates the kinds that are not committed, then
# runs mcbench on the committed demo sequence, the generated kinds and the real sequences in
# ../shared/corpus/real. Prints mcbench's markdown tables; writes OUT_DIR/bench.json.
#   corpus/measure.sh BUILD_DIR [OUT_DIR]      (BUILD_DIR has tools/mccorpus, bench/mcbench)
# Environment: FRAMES (default 30), RESOLUTION (default 48), SAMPLES (default 10000),
# SHARED (default ../shared beside the repository).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:?usage: corpus/measure.sh BUILD_DIR [OUT_DIR]}
OUT_DIR=${2:-$(mktemp -d)}
FRAMES=${FRAMES:-30}
RESOLUTION=${RESOLUTION:-48}
SAMPLES=${SAMPLES:-10000}
SHARED=${SHARED:-../shared}
mkdir -p "$OUT_DIR"

sequences=("blobs-demo=corpus/sequences/blobs")
for kind in static rigid blobs splash torus cube; do
  "$BUILD_DIR/tools/mccorpus" "$kind" -o "$OUT_DIR/$kind" --frames "$FRAMES" \
    --resolution "$RESOLUTION" --seed 1
  sequences+=("$kind-r$RESOLUTION=$OUT_DIR/$kind")
done
for real in tvmc-collision horse-gallop; do
  if [ -d "$SHARED/corpus/real/$real" ]; then
    sequences+=("$real=$SHARED/corpus/real/$real")
  else
    echo "measure.sh: $SHARED/corpus/real/$real not found, skipped" >&2
  fi
done

echo "Command: corpus/measure.sh $BUILD_DIR (FRAMES=$FRAMES RESOLUTION=$RESOLUTION SAMPLES=$SAMPLES)"
"$BUILD_DIR/bench/mcbench" --qp 11 --cl 7 --samples "$SAMPLES" --json "$OUT_DIR/bench.json" \
  "${sequences[@]}"
