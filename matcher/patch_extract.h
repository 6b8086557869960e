// Patch extraction and validation: thesis §4.1 (first two paragraphs and the three-item
// criteria list), with the disk requirement of §4.2's parametrization.
//
// A patch grows geodesically from a seed SurfacePoint: Dijkstra over mesh edges, started from
// the seed triangle's three corners at their Euclidean distance to the seed point (Dijkstra
// 1959; the "floor" the issue names - an upper bound of the geodesic distance that is exact
// along edges). A triangle joins the patch once its farthest corner is settled, until the
// patch reaches the requested area or geodesic radius. The target patch grows larger than the
// source (§4.1: "the target patch is simply expanded a bit further"), by `target_area_scale`.
//
// Validation (§4.1 list: no edge in more than two triangles, every triangle shares an edge,
// every vertex fan connectable) and the disk requirement (one component, one boundary loop,
// Euler characteristic 1) are enforced by trimming where that is local - small enclosed holes
// are filled with the parent triangles they enclose, fans hanging on a nonmanifold vertex and
// pieces not edge-connected to the seed are dropped - and by rejection with a counted reason
// otherwise.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::match {

// Adjacency a parent surface needs for repeated extraction; build once per frame.
struct PatchContext {
  Adjacency vertex_triangles;  // vertex -> incident triangles
};
PatchContext make_patch_context(const Surface& parent);

struct PatchOptions {
  double area = 0.0;    // stop once the patch area reaches this (0: no area limit)
  double radius = 0.0;  // stop at this geodesic distance from the seed (0: no radius limit)
  // At least one of area and radius must be positive.
  uint32_t max_triangles = 1u << 20;  // hard cap on the grown patch (bounds memory and time)
  double target_area_scale = 2.0;     // target_options(): area x scale, radius x sqrt(scale)
  bool trim = true;                    // fill holes / drop fans; false: validate only
  bool shrink_to_disk = true;          // with trim: when the grown patch cannot be trimmed
                                       // to a disk (it wrapped around a thin part, or met a
                                       // large hole), keep the largest disk-shaped prefix of
                                       // the growth instead (bisection)
  uint32_t max_hole_triangles = 64;   // holes enclosing at most this many triangles are filled
  double shrink_tolerance = 0.0;  // shrink_to_disk may stop this fraction of the growth
                                  // short of the largest disk prefix (fewer probes; 0:
                                  // the largest, see spec/MATCHING.md)
};

// The options for the target patch of a pair: larger by target_area_scale.
PatchOptions target_options(const PatchOptions& source);

// Why a patch cannot be used (counted per reason in PatchStats).
enum class PatchReject : uint8_t {
  kNone = 0,
  kSeedExcluded,           // the seed triangle is excluded (already matched) or invalid
  kEmpty,                  // nothing left after trimming
  kNonmanifoldEdge,        // criterion 1 (an edge in more than two triangles)
  kIsolatedTriangle,       // criterion 2 (a triangle sharing no edge)
  kNonmanifoldVertex,      // criterion 3 (a vertex fan not connectable)
  kInconsistentOrientation,
  kClosed,                 // no boundary: a whole closed component, not a disk
  kMultipleBoundaries,     // more than one boundary loop (a hole too large to fill)
  kNotGenusZero,           // one boundary loop but Euler characteristic != 1 (handles)
  kDisconnected,           // more than one vertex-connected component (validate only)
  kDegenerateTriangle,     // a triangle with a repeated vertex (the parent was not
                           // preprocessed; trimming drops them)
};
inline constexpr int kPatchRejectCount = 12;
std::string_view patch_reject_name(PatchReject r);

struct Patch {
  Surface mesh;                         // local vertices and triangles
  std::vector<uint32_t> vertex_ids;     // local vertex -> parent vertex
  std::vector<uint32_t> triangle_ids;   // local triangle -> parent triangle
  std::vector<uint32_t> boundary_loop;  // local vertex ids, ordered with the patch on the left
                                        // (each boundary triangle's own edge direction)
  std::vector<double> vertex_distance;  // geodesic (Dijkstra) distance of each local vertex
                                        // from the seed point
  SurfacePoint seed;                    // in the parent
  Vec3 seed_position = Vec3::Zero();
  double area = 0.0;
  double radius = 0.0;                  // largest vertex_distance
  uint32_t holes_filled = 0;
  uint32_t triangles_trimmed = 0;      // grown (plus filled) triangles not in the patch
  bool shrunk = false;                  // shrink_to_disk took a smaller prefix of the growth
  PatchReject reject = PatchReject::kNone;
  bool valid() const { return reject == PatchReject::kNone; }
};

// Counts of rejections and trims over many extractions.
struct PatchStats {
  std::array<uint64_t, kPatchRejectCount> rejected{};  // index = PatchReject
  uint64_t extracted = 0;          // patches that came out valid
  uint64_t holes_filled = 0;       // enclosed holes closed with parent triangles
  uint64_t triangles_trimmed = 0;  // triangles dropped by trimming
  uint64_t shrunk = 0;             // patches shrunk to a disk (shrink_to_disk)
  void add(PatchReject r) { ++rejected[size_t(r)]; }
  void add_patch(const Patch& p);  // counts its reason, holes and trims
};

// Grows a patch around `seed` on `parent`. `excluded` (empty, or one flag per parent
// triangle) marks triangles that may not be used (already matched). The returned patch may
// be rejected (patch.reject != kNone; its mesh then holds what was grown, for diagnostics).
// Fails only for bad arguments: a seed triangle out of range, no positive area or radius,
// a context or exclusion list of the wrong size.
StatusOr<Patch> extract_patch(const Surface& parent, const PatchContext& context,
                              const SurfacePoint& seed, const PatchOptions& options,
                              std::span<const uint8_t> excluded = {});

// The local mesh of parent triangles `tris` (in the given order; duplicates ignored), with
// vertex_ids, triangle_ids and area set and nothing validated.
Patch local_patch(const Surface& parent, std::span<const uint32_t> tris);

// Builds a patch from given parent triangles (in the given order; duplicates ignored) and
// validates it without trimming: for malformed-patch tests and for callers that remove
// triangles from a patch (§4.2 check 4). vertex_distance and seed are left empty / zero.
StatusOr<Patch> patch_from_triangles(const Surface& parent,
                                     std::span<const uint32_t> triangle_ids);

// Checks the §4.1 criteria and the disk requirement on patch.mesh; sets patch.reject and, for
// a valid patch, patch.boundary_loop. Returns patch.reject.
PatchReject validate_patch(Patch& patch);

}  // namespace mc::match
