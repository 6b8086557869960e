// Validation of an aligned parametrization pair (thesis §4.2, checks 1-4 after Figure 4.1):
//   1. neither parametrization self-intersects (all triangles counter-clockwise, simple
//      boundary: with a disk this is an embedding);
//   2. the source parametrization lies inside the target's boundary polygon;
//   3. both patches have genus 0 (topological disks; matcher/manifold.h);
//   4. the target triangles the source does not need are found (those the merged
//      parametrization of §4.3 gives no piece), so the caller can drop them and retry.
// Check 2 tolerates contact: a source boundary vertex on the target boundary (an anchor whose
// closest target point is a target boundary point) is inside when within `tolerance` of it.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "matcher/parameterize.h"
#include "matcher/patch_error.h"

namespace mc::match {

enum class PairReject : uint8_t {
  kNone = 0,
  kSourceNotDisk,          // check 3 on the source
  kTargetNotDisk,          // check 3 on the target
  kSourceSelfIntersects,   // check 1 on the aligned source parametrization
  kTargetSelfIntersects,   // check 1 on the target parametrization
  kSourceOutsideTarget,    // check 2
};
std::string_view pair_reject_name(PairReject r);

struct PairValidation {
  PairReject reject = PairReject::kNone;
  InjectivityReport source, target;
  uint32_t outside_points = 0;      // source boundary vertices/midpoints outside the target
  uint32_t boundary_crossings = 0;  // source/target boundary edges properly crossing
  std::vector<uint32_t> necessary_target_triangles;  // check 4 (ascending); filled when valid
  std::vector<OverlayPiece> overlay;  // the merged parametrization check 4 used; when valid
  bool valid() const { return reject == PairReject::kNone; }
};

struct PairPlanar {
  const Surface* surface = nullptr;       // the patch (3D), for the topology check
  std::span<const Vec2> uv;               // its parametrization (aligned for the source)
  std::span<const uint32_t> boundary;     // its boundary loop (counter-clockwise)
};

// Runs checks 3, 1, 2 (stopping at the first failure) and then 4. `tolerance` is an absolute
// uv distance (callers pass a small fraction of the uv extent).
PairValidation validate_pair(const PairPlanar& source, const PairPlanar& target,
                             double tolerance);

// Winding-number point-in-polygon test; points within `tolerance` of an edge count as inside.
bool inside_polygon(const Vec2& p, std::span<const Vec2> uv, std::span<const uint32_t> loop,
                    double tolerance);

}  // namespace mc::match
