// The coded strip (format 1.5, spec/FORMAT.md "Strip coding"): the remainder triangles that
// touch the reused region, coded as references to vertices the decoder already has instead of
// as Draco triangles with welded points.
//
// Between the reused region's boundary and the rest of the remainder lies a band of triangles
// with one or two reused corners (the strip). In a Draco remainder each of its reused corners
// is a welded point: a quantized position the decoder only snaps onto a vertex it already has.
// On tvmc-collision the strip's 9,319 triangles and 4,325 welded points were 15.5 KB of the
// 41.8 KB of remainders (spec/MATCHING.md "Open: what the rest of the seam costs"). Here each
// strip triangle is coded against the edges the decoder already has open: the reused region's
// boundary, the open edges of the decoded remainder, and the strip triangles before it. A
// triangle usually shares an open edge of the one before it (the band is a zipper), and its
// third corner is usually a neighbour of that edge's ends along an open edge, so a triangle
// costs a few adaptive binary decisions (format/range_coder.h); any other triangle is coded
// with explicit vertex indices.
//
// The decoder's work is bounded by its input: each triangle scans the open edges at two
// vertices, and the scans together may not pass kStripWorkBase + kStripWorkFactor x (edges),
// however a hostile stream piles edges on one vertex.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

inline constexpr uint64_t kStripWorkBase = uint64_t(1) << 20;
inline constexpr uint64_t kStripWorkFactor = 16;

// What the strip is coded against, in the decoded frame's numbering (reused vertices first,
// then the remainder's new vertices): the number of vertices so far, the reused region's
// boundary edges as ascending (a << 32 | b) keys (directed as their triangle has them), and the
// remainder's triangles as output (welded corners are reused vertices).
struct StripRegion {
  uint32_t vertex_count = 0;
  std::span<const uint64_t> reused_boundary;
  std::span<const Triangle> remainder;
};

// The strip's triangles in the order the encoder chose and the decoder rebuilds, each rotated
// as decoded, and their coded bytes (empty for no triangles).
struct CodedStrip {
  std::vector<Triangle> triangles;
  std::vector<uint8_t> bytes;
};

// Codes `strip` (corners below region.vertex_count, three distinct corners each, any order).
// kInvalidArgument for a corner out of range or a degenerate triangle.
StatusOr<CodedStrip> encode_strip(const StripRegion& region, std::span<const Triangle> strip);

// Decodes `count` strip triangles from `bytes`. kCorruptStream when the bytes do not decode to
// `count` valid triangles using exactly the bytes given, kLimitExceeded past the work bound.
// The caller bounds `count` before calling (the decoder allocates 12 bytes a triangle).
StatusOr<std::vector<Triangle>> decode_strip(const StripRegion& region, uint32_t count,
                                             std::span<const uint8_t> bytes);

}  // namespace mc
