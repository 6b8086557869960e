// Splits of reused triangles (format 1.8, spec/FORMAT.md "Reuse splits"): new vertices inside
// the reused region, where the reused tessellation stays too far from the new frame.
//
// A reused region is another tessellation of (nearly) the surface of the new frame. Where the
// new surface bends between the reused vertices, a reused edge or triangle cuts across the
// crease and lies off it by about the chord error h^2 kappa / 8 whatever the residuals do
// (spec/MATCHING.md "Blobs: the re-tessellation limit"); until 1.8 the encoder dropped the reuse
// there, and the remainder that took its place had to be joined to the reuse around it by a
// seam (on tvmc-collision frames 19-24, hundreds of such places kept every frame a keyframe).
// A split puts one vertex in instead: in the middle of a reused edge that has a reused
// triangle on each side (both become two), or at a reused triangle's centroid (it becomes
// three), moved along the split's normal by a quantized offset, so that the surface now passes
// through the new frame there. The region's boundary is never split, so the seam, the weld
// rule, the fill rule and the strip see the same boundary as without splits.
//
// The decoder's work is linear in the splits: each one is a constant number of lookups and
// updates of an index of the region's directed edges (built at the first edge split), and the
// caller bounds the count before any of it is allocated.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

struct ReuseSplit {
  uint32_t triangle = 0;  // index into the region's triangles as split so far
  // 0: at the triangle's centroid (one triangle becomes three); k in 1..3: in the middle of the
  // triangle's edge from corner k - 1 to corner k mod 3 (it and the triangle across become two
  // each).
  uint8_t edge = 0;
  int32_t offset = 0;  // along the split's normal, in quantization steps
  bool operator==(const ReuseSplit&) const = default;
};
inline constexpr uint8_t kSplitKinds = 4;

// Where a split puts its vertex before the offset: the centroid or edge middle, and the unit
// normal it moves along (zero where the triangles there have no area).
struct SplitPlace {
  std::array<double, 3> base{}, normal{};
  uint32_t across = UINT32_MAX;  // an edge split's other triangle
};

// The work of finding the triangles across the split edges: scans of the triangles at a
// vertex, at most kSplitWorkBase + kSplitWorkFactor x the region's triangles in all
// (kLimitExceeded beyond), however a hostile stream piles triangles on one vertex.
inline constexpr uint64_t kSplitWorkBase = uint64_t(1) << 20;
inline constexpr uint64_t kSplitWorkFactor = 16;

// Applies splits to a reused region in place: `mesh` holds the region's vertices (positions as
// decoded) and triangles; each split appends one vertex and two triangles and rewrites one or
// two triangles (spec/FORMAT.md "Reuse splits" gives the corners).
class ReuseRefiner {
 public:
  // `boundary`: the region's boundary edges as (from << 32 | to) keys; an edge between two of
  // their ends (a chord) is not split, so the region's edges between boundary vertices, all
  // that the fill rule reads of them, stay the unsplit region's.
  explicit ReuseRefiner(Mesh& mesh, std::span<const uint64_t> boundary = {});
  // kCorruptStream when `triangle` is out of range, `edge` above 3, or an edge split's edge is
  // degenerate, a chord, or has not exactly one triangle on each side (the region's boundary,
  // or an edge shared by more); kLimitExceeded past the work bound.
  StatusOr<SplitPlace> place(uint32_t triangle, uint8_t edge);
  // As place(), and kCorruptStream for a vertex that is not finite. `corners`, when given,
  // gets the corners the new vertex lies between (an edge split's two, UINT32_MAX third).
  Status apply(const ReuseSplit& split, double step, std::array<uint32_t, 3>* corners = nullptr);

 private:
  void index_triangles();
  void add_incidence(uint32_t vertex, uint32_t triangle);
  // The triangles that have the directed edge (from, to): how many (0, 1 or 2 for "more"), and
  // the first.
  StatusOr<std::pair<int, uint32_t>> edge_owners(uint32_t from, uint32_t to);

  Mesh& mesh_;
  std::vector<uint8_t> on_boundary_;  // per vertex of the unsplit region
  // Built at the first edge split: the triangles at each vertex then, and those that
  // came to a vertex since. An entry may be stale (a split took the vertex from the triangle):
  // a scan checks the triangle itself.
  bool indexed_ = false;
  VertexTriangles incidence_;
  std::unordered_map<uint32_t, std::vector<uint32_t>> added_;
  uint64_t work_ = 0, budget_ = 0;
};

// Applies `splits` in order (their corners appended to `corners` when given). kLimitExceeded when
// the region would pass `max_elements` vertices or triangles (checked before anything is
// allocated), otherwise as ReuseRefiner::apply().
Status apply_reuse_splits(Mesh& mesh, std::span<const ReuseSplit> splits, double step,
                          uint64_t max_elements, std::span<const uint64_t> boundary,
                          std::vector<std::array<uint32_t, 3>>* corners = nullptr);

// The Splits field: each split's triangle as the difference from the one before (the first
// from 0) and its offset, each in a signed Elias-gamma code whose bit length is coded with
// adaptive probabilities (format/range_coder.h), and its kind in two adaptive bits. An encoder
// that lists its splits by ascending triangle where it can codes small differences. Empty for
// no splits.
std::vector<uint8_t> encode_reuse_splits(std::span<const ReuseSplit> splits);
// `count` splits from `bytes`; kCorruptStream unless they decode to valid values (a triangle
// in 0..2^32-1, a kind in 0..3, an int32 offset) using exactly the bytes given. The caller
// bounds `count`.
StatusOr<std::vector<ReuseSplit>> decode_reuse_splits(std::span<const uint8_t> bytes,
                                                      uint32_t count);

}  // namespace mc
