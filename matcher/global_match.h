// Global bijective matching of two meshes (thesis ch. 5, Algorithms 4 and 5, and the
// improvements of ch. 7): seed pairs -> patch pairs (matcher/patch_pair) -> a set of
// non-overlapping, connected, synchronized patches whose union map is bijective.
//
// INTERFACE DRAFT (the lead, session 2): declared here so the codec can be written against it
// while it is implemented; the implementation lands in global_match.cpp.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/patch_pair.h"
#include "matcher/seed_points.h"
#include "matcher/surface.h"

namespace mc::match {

// Where the seed pairs come from.
enum class Seeding : uint8_t {
  kDescriptors = 0,  // thesis ch. 3: Gabor descriptors + curvature (any motion)
  kIdentity = 1,     // small motion (consecutive cache frames, the codec's fast path): seeds
                     // spread over the source, each paired with its closest target point, and
                     // ICP started from the identity
};

struct MatchOptions {
  Seeding seeding = Seeding::kDescriptors;
  SeedOptions seeds;        // kDescriptors
  PairOptions pair;         // patch pair pipeline; pair.patch.area is replaced per stage
  // Acceptance (§5.1): a patch is kept when its relative error (error_rel below) is under this.
  double max_error_rel = 1e-6;
  int threads = 0;          // 0: hardware concurrency; results do not depend on it
};

// One accepted patch. Triangle and vertex ids are those of the meshes given to match_meshes.
struct MatchedPatch {
  PatchPair pair;  // source/target patches (local <-> parent ids), ICP, maps, error;
                   // pair.map is the final (synchronized) bijective map
  std::vector<uint32_t> source_triangles;  // parent triangle ids on the source
  std::vector<uint32_t> target_triangles;  // parent triangle ids on the target used by the patch
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // p_target ≈ rotation p + translation
  Vec3 translation = Vec3::Zero();
  double source_area = 0.0, target_area = 0.0;
  double error = 0.0;      // Ẽ_tot (eq. 4.23) = pair.error.e_tot_normalized
  double error_rel = 0.0;  // Ẽ_tot / diag², diag of the two meshes' joint bounding box
};

struct MatchResult {
  std::vector<MatchedPatch> patches;  // in acceptance order
  double source_area = 0.0, target_area = 0.0;
  double source_area_fraction = 0.0, target_area_fraction = 0.0;  // matched / total
  double error_per_area = 0.0;      // sum of errors / matched target area
  double error_per_area_rel = 0.0;  // the same / diag²
  double diagonal = 0.0;            // of the pair's bounding box
};

// Matches `source` to `target`. Fails only for bad arguments or internal errors; two meshes
// with nothing in common give an empty result.
StatusOr<MatchResult> match_meshes(const Surface& source, const Surface& target,
                                   const MatchOptions& options = {});

}  // namespace mc::match
