// The fill rule (format 1.4, spec/FORMAT.md "Fill rule"): the triangles that close the gaps
// between a predicted frame's reused region and its welded remainder, derived from both by the
// decoder instead of being coded.
//
// After the seam is snapped (codec/seam_zipper.h), what lies between the reused region's
// boundary and the remainder's edges between reused vertices is a set of polygons whose
// corners are all reused vertices. Their triangles cost as much in a Draco remainder as any
// other (three welded points and their connectivity: on tvmc-collision 1,659 of the 18,707
// remainder triangles, 7.0 KB of its 44.2 KB of remainders). Both sides find the polygons the
// same way, as cycles of the directed gap edges, and cut them by the same ear clipping, in
// binary64 arithmetic written out in the specified order, so the derived triangles are the
// encoder's to the bit. The encoder's seam (zip_seam) fills its gaps with this function too:
// there is one fill, whether it is coded or derived.
//
// Everything here is bounded by its input: tracing visits every gap edge once, and the ear
// clipping's work (the corners scanned for each cut) may not pass
// kFillWorkBase + kFillWorkFactor x gap edges, however a hostile stream lays out the region.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

inline constexpr uint64_t kFillWorkBase = uint64_t(1) << 20;
inline constexpr uint64_t kFillWorkFactor = 64;

// A directed edge (from, to) between two reused vertices (canonical indices).
using ReusedEdge = std::array<uint32_t, 2>;

// The directed edges of `triangles` whose two corners are both below `reused_count` (the
// decoded frame's numbering: reused vertices first), a != b, in triangle order.
std::vector<ReusedEdge> edges_between_reused(std::span<const Triangle> triangles,
                                             uint32_t reused_count);

// The reused region as the fill rule sees it: the output positions of its vertices, its
// boundary edges (the directed edges (a, b) of its triangles whose undirected edge occurs once
// among their edges) as ascending (a << 32 | b) keys, and its distinct edges as each vertex's
// neighbours of lower index, lower[offsets[v]] .. lower[offsets[v + 1] - 1]. The decoder has
// all of it from the edge index it keeps for the residual prediction; FillIndex builds it from
// triangles.
struct FillRegion {
  std::span<const Vec3f> positions;
  std::span<const uint64_t> boundary;
  std::span<const uint32_t> offsets, lower;
};

struct FillIndex {
  std::vector<uint64_t> boundary;
  std::vector<uint32_t> offsets, lower;
  static FillIndex of(std::span<const Triangle> triangles, size_t vertices);
};

// The fill rule, given the remainder's directed edges between reused vertices (any order,
// repeats allowed). On success `triangles` holds the fill, polygon by polygon in the order
// traced, each in the order cut; otherwise `status` is kCorruptStream (a gap that does not
// close into cycles, or a polygon with no ear to cut) or kLimitExceeded (the ear clipping's
// work bound), and `trouble` lists the reused vertices where it failed, for an encoder to drop
// the reuse around.
struct SeamFill {
  std::vector<Triangle> triangles;
  Status status;
  std::vector<uint32_t> trouble;
};
SeamFill fill_seam_gaps(const FillRegion& region, std::span<const ReusedEdge> remainder_edges);
SeamFill fill_seam_gaps(const Mesh& reused, std::span<const ReusedEdge> remainder_edges);

}  // namespace mc
