// The labels of a predicted frame coded by their neighbours (format 1.6, spec/FORMAT.md "Label
// coding"): which patch, if any, reuses each triangle of the reference.
//
// Until 1.5 the labels were (label, run) varint pairs in the reference's triangle order,
// compressed by zstd. Patches are areas of the surface, but a run ends wherever the triangle
// order leaves one, so on deforming frames (tens of patches) the runs were 28% of the
// predicted bytes of tvmc-collision (14.3 of 50.2 KB) and 1.0-1.7 KB of each 4-6 KB predicted
// frame of `mccorpus blobs`. Here each triangle's label is predicted from the labels of the
// last triangles before it at its three corners. Where those agree (inside a patch) the
// triangle costs nothing: a gap, coded at the first such triangle and after each exception,
// counts them up to the next exception. Elsewhere "it is the most common of them, else the
// next" are adaptive binary decisions (format/range_coder.h). A label none of them predicts is
// coded as its rank among the 16 labels used most recently (truncated unary, adaptive), or in
// bypass bits when it is none of those.
//
// The decoder keeps one label per vertex and spends O(1) work a triangle. (The triangles
// across the three edges predict about 10% better, spec/MATCHING.md "Labels by their
// neighbours", but finding them took 140 microseconds a tvmc-collision frame, as long as the
// rest of a predicted frame's decoding.)
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

// How many recently used labels the explicit code ranks (spec/FORMAT.md "Label coding").
inline constexpr uint32_t kRecentLabels = 16;
// The longest Exp-Golomb prefix of a gap between exceptions (a gap is below 2^33).
inline constexpr int kMaxGapPrefix = 32;

// Codes `labels` (one per triangle of `triangles`, each at most `patches`). The encoder and
// decoder see the same triangles: the reference frame's, in decoded order. Empty when there
// are no triangles.
std::vector<uint8_t> encode_context_labels(std::span<const Triangle> triangles,
                                           std::span<const uint32_t> labels, uint32_t patches);

// Decodes one label per triangle from `bytes`. kCorruptStream when the bytes do not decode to
// labels of at most `patches` using exactly the bytes given.
StatusOr<std::vector<uint32_t>> decode_context_labels(std::span<const Triangle> triangles,
                                                      uint32_t patches,
                                                      std::span<const uint8_t> bytes);

}  // namespace mc
