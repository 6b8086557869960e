// Global bijective matching of two meshes (thesis ch. 5, Algorithms 4 and 5, and the
// improvements of ch. 7): seed pairs -> patch pairs (matcher/patch_pair) -> a set of
// non-overlapping, connected, synchronized patches whose union map is bijective.
//
// Algorithm 4 as implemented (details, defaults and measurements: spec/MATCHING.md, "Global
// matching"):
//   1. seed pairs: kDescriptors from find_seeds (ch. 3); kIdentity from a Poisson-disk spread
//      of source points (spacing tied to the patch radius, deterministic order), each paired
//      with its closest target point, ICP starting from the identity;
//   2. every seed pair is matched non-adaptively (match_patch_pair), in parallel; the valid
//      pairs under the acceptance threshold are sorted by error (lines 8-9);
//   3. greedy acceptance from the lowest error (line 10): a pair is taken when it does not
//      collide with a patch taken in the same round; a colliding one is re-matched in the next
//      round against the grown exclusion (adaptive: a new patch may not use source triangles
//      of accepted patches, nor interior target triangles of their images; it may use their
//      boundary target triangles so that patches can connect), synchronized with the
//      neighbours it shares source boundary vertices with (§5.1, matcher/patch_sync), and
//      checked not to overlap their images;
//   4. expansion (line 11): seeds on the unmatched side of the matched source domain's
//      boundary, each started from the transform of the neighbouring patch, with the patch
//      area reduced stage by stage (patch_area_fractions).
// Rounds are evaluated in parallel over `threads` and accepted in a fixed order, so the
// result depends only on the input and the options, never on the thread count.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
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

// PairOptions with the defaults global matching uses (see MatchOptions::pair).
inline PairOptions global_pair_defaults() {
  PairOptions p;
  p.icp.convergence = 1e-3;
  p.icp_region_steps = 0;
  p.max_expansions = 1;
  return p;
}

struct MatchOptions {
  Seeding seeding = Seeding::kDescriptors;
  SeedOptions seeds;        // kDescriptors
  // Patch pair pipeline; pair.patch.area/radius, pair.icp_initial, pair.trim_target and
  // pair.build_map are set per candidate. Defaults differ from PairOptions' own where measured
  // (spec/MATCHING.md, "Global matching"): ICP convergence 1e-3 of the patch diagonal (the
  // error threshold judges the result; 1e-7 left half the pairs "not converged", oscillating
  // between inlier sets), and no enlarged ICP support regions (3x the cost, less area).
  PairOptions pair = global_pair_defaults();
  // Acceptance (§5.1): a patch is kept when its relative error (error_rel below) is under this.
  double max_error_rel = 1e-6;
  int threads = 0;          // 0: hardware concurrency; results do not depend on it
  // Patch area per stage as fractions of the source area: stage 0 for the initial seeds
  // (Algorithm 4 line 10), the following ones for the boundary expansion (line 11). Stage 0
  // is clamped to [min_patch_triangles, max_patch_triangles] x the mean source triangle area;
  // later stages keep their ratio to stage 0, floored at min_patch_triangles.
  std::vector<double> patch_area_fractions = {1.0 / 16, 1.0 / 32, 1.0 / 64};
  double min_patch_triangles = 60;
  double max_patch_triangles = 1500;
  // kIdentity: seeds at least seed_spacing x the stage-0 patch radius (sqrt(area / pi))
  // apart. Expansion seeds use the same factor with each stage's radius.
  double seed_spacing = 2.0;
  // Ch. 7 dynamic patch size: an acceptable pair is re-matched at grow_factor x its area, up to
  // grow_steps times, while it stays valid and under the threshold (0: fixed sizes).
  int grow_steps = 0;
  double grow_factor = 2.0;
  // Source patches also stop at radius_factor x sqrt(area / pi) geodesically (0: area only).
  double radius_factor = 1.5;
  // Expansion (line 11) moves to the next, smaller size after this many passes in a row add
  // no patch (each pass seeds frontier triangles not tried before at this size).
  int idle_passes = 2;
  // Expansion seeds are not placed within failed_spacing x the stage radius of a seed whose
  // pair failed at that size (0: off).
  double failed_spacing = 1.0;
  int max_rounds = 8;       // acceptance rounds per stage (each re-matches deferred pairs)
  // Ch. 7 soft constraint: weight of the point-to-point terms pulling already matched source
  // vertices near a new seed to their images (IcpConstraint). 0: off.
  double neighbour_weight = 1.0;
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
  double error_per_area = 0.0;      // area-weighted mean of Ẽ_tot: sum E_tot / sum (A_s + A_t)
  double error_per_area_rel = 0.0;  // the same / diag²
  double diagonal = 0.0;            // of the pair's bounding box
  // Diagnostics: candidate pairs matched (match_patch_pair calls), those valid, those
  // rejected by the threshold, by synchronization and by the overlap check.
  uint64_t candidates = 0, valid_candidates = 0, over_threshold = 0, sync_failed = 0,
           overlapping = 0;
  std::map<std::string, uint64_t> invalid_reasons;  // PatchPair::reason of invalid candidates
  PairTimings pair_timings;  // thread CPU ms of match_patch_pair's stages, over all candidates
  double sync_ms = 0.0;      // thread CPU ms of synchronize_pair, over all candidates
};

// Matches `source` to `target` (preprocessed surfaces: matcher/preprocess). Fails only for
// bad arguments (empty meshes, out-of-range indices, non-finite positions, bad options) or
// internal errors; two meshes with nothing in common give an empty result.
StatusOr<MatchResult> match_meshes(const Surface& source, const Surface& target,
                                   const MatchOptions& options = {});

}  // namespace mc::match
