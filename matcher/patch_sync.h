// Synchronizing a new patch pair with the already matched patches it touches: thesis §5.1
// ("Connecting patches", eqs. 5.1-5.2, Algorithm 5).
//
// A source vertex on the boundary of an accepted patch Q has one target image q(v) (a point
// on a target triangle). When a new pair P shares that vertex, §5.1 asks that P map it, and
// the shared boundary curve, to the same target points as Q. The thesis copies the
// coordinates of Q's parametrizations into P's, which first needs a similarity fit (Algorithm
// 5, lines 4-5) because the two parametrizations live in unrelated planar frames. Here the
// shared target triangles belong to both target patches (global_match lets a new target patch
// use the boundary triangles of accepted ones), so q(v) is expressed directly in P's own
// target parametrization (the barycentrics of q(v) in its target triangle, read in P_t's uv).
// The anchor then already lies in P's frame: the similarity of lines 4-5 is the identity and
// is skipped (spec/MATCHING.md, "Global matching"). Line 6 is kept: the source
// parametrization is re-deformed by the Laplacian alignment (matcher/laplacian_align) with
// the shared vertices anchored at those uv points and the other boundary vertices at their
// previous anchors (their closest target points); the pair is then validated again (§4.2
// checks 1-3), its error recomputed (§4.3) and its map rebuilt (§4.2).
//
// Closest-point alignment (not in the thesis; spec/MATCHING.md): before the Laplacian
// deformation, every source vertex (not only the boundary) is first placed at the target uv of
// its closest point on the ICP-aligned target patch - the shared boundary vertices at their
// images. When that map is an embedding inside the target (checks 1-2), it is kept: on a
// surface matched to itself it is the identity (zero error), and for small motions it follows
// the geometry instead of the two flattenings' distortion, which the boundary-only Laplacian
// alignment leaves in the interior. Otherwise the thesis's boundary-anchored deformation is
// used.
//
// Result: every shared boundary vertex maps to q(v) exactly (up to rounding), through P and
// through Q. A shared boundary edge whose two images lie in one target triangle maps to the
// same straight segment through both patches (both maps are affine there); an edge whose image
// crosses target edges agrees at its end points only (the thesis's re-triangulation of the
// parametrizations along the curve is not done).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/patch_pair.h"

namespace mc::match {

// Target images of source vertices already on the boundary of accepted patches, indexed by
// parent source vertex: has_image[v] != 0 when image[v] (a point on the parent target
// mesh) is set.
struct SharedImages {
  std::span<const uint8_t> has_image;
  std::span<const SurfacePoint> image;
};

struct SyncOptions {
  bool project_interior = true;  // try the closest-point alignment first (see above)
};

struct SyncReport {
  uint32_t shared_vertices = 0;  // source boundary vertices with an image
  bool projected = false;         // the closest-point alignment was kept
  double max_anchor_shift = 0.0;  // largest uv move of a shared vertex's anchor
  bool valid = true;              // false: pair.valid was cleared, pair.reason says why
};

// Synchronizes a valid pair (from match_patch_pair, with PairOptions `options`) with the
// images in `shared`. With no shared vertex and project_interior off the pair is left as it
// is (its map is built when match_patch_pair did not build one). When the pair becomes
// invalid (an image outside P's target patch, a fold, the source leaving the target) it is
// marked so (pair.valid = false, pair.reason = "sync_..."); errors are for bad arguments.
StatusOr<SyncReport> synchronize_pair(PatchPair& pair, const SharedImages& shared,
                                      const PairOptions& options, const SyncOptions& sync = {});

// The target surface points (on the parent target mesh) that `pair`'s map gives its source
// boundary vertices, in the order of pair.source_param.boundary; nullopt where the image falls
// outside the target parametrization (or the pair has no map).
std::vector<std::optional<SurfacePoint>> boundary_images(const PatchPair& pair);

}  // namespace mc::match
