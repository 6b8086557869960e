// One seed pair -> a validated patch pair with its bijective map and error: the whole of
// thesis chapter 4 glued together (§4.1 extraction and ICP, §4.2 parametrization, Laplacian
// alignment, pair validation with target expansion, §4.3 error).
//
//   1. grow the source patch around the source seed and the (larger) target patch around the
//      target seed (matcher/patch_extract);
//   2. rigidly align the source patch to the target (matcher/icp, Algorithm 3, eq. 4.2);
//   3. flatten both patches (matcher/parameterize);
//   4. anchor each source boundary vertex at the target-parametrization coordinate of its
//      closest point on the target patch and deform the source parametrization onto those
//      anchors (matcher/laplacian_align, eqs. 4.3-4.13);
//   5. validate the pair (matcher/pair_validate, checks 1-4); on failure grow the target by
//      `expansion_factor` and retry from 2, at most `max_expansions` times; on success drop
//      the target triangles the source does not need (check 4) when what is left is a disk;
//   6. measure the error (matcher/patch_error, eqs. 4.19-4.23) and build the map
//      (matcher/patch_map).
#pragma once

#include <optional>
#include <string>

#include "base/status.h"
#include "matcher/icp.h"
#include "matcher/laplacian_align.h"
#include "matcher/pair_validate.h"
#include "matcher/parameterize.h"
#include "matcher/patch_error.h"
#include "matcher/patch_extract.h"
#include "matcher/patch_map.h"

namespace mc::match {

struct PairOptions {
  PatchOptions patch;  // the source patch; the target uses target_options(patch)
  IcpOptions icp;
  ParamOptions param;
  AlignOptions align;
  int max_expansions = 2;          // target re-grown at most this many times
  double expansion_factor = 1.5;   // area factor per expansion
  double contact_tolerance = 1e-6;  // check 2 tolerance, relative to the target uv extent
  bool trim_target = true;          // drop unnecessary target triangles (check 4)
  bool build_map = true;            // fill PatchPair::map
  // ICP start (global matching, matcher/global_match): when set, ICP runs from this transform
  // (icp_align) instead of the seed-frame candidates (icp_from_seeds) - the small-motion path
  // starts from the identity. `icp_constraint` (not owned, may be null) is the soft constraint
  // of ch. 7 passed to either entry point.
  std::optional<RigidTransform> icp_initial;
  const IcpConstraint* icp_constraint = nullptr;
  // ICP support region: when the patch pair's fit is not geometrically stable
  // (IcpResult::stability below `min_icp_stability`: a nearly spherical or cylindrical patch
  // turns about its axis by whatever the tessellation noise says), the motion is re-estimated
  // on source/target regions grown around the same seeds by `icp_region_growth` (area) per
  // step, at most `icp_region_steps` times, each ICP starting from the previous motion. A
  // larger region's motion is kept only when it converged and is more stable. 0 steps: off.
  double min_icp_stability = 0.005;
  double icp_region_growth = 2.0;
  int icp_region_steps = 2;
  // Step 4: when the alignment with every source boundary vertex anchored folds, anchor every
  // 2nd, 4th, ... boundary vertex, up to this stride, keeping at least `min_anchors` anchors
  // (1: always all of them).
  int max_anchor_stride = 8;
  int min_anchors = 8;
};

// Thread CPU time of each stage of one match_patch_pair call, summed over target attempts (ms).
struct PairTimings {
  double extract = 0, icp = 0, parametrize = 0, align = 0, validate = 0, error = 0, map = 0;
  double total() const { return extract + icp + parametrize + align + validate + error + map; }
};

struct PatchPair {
  Patch source, target;          // in their own meshes' coordinates (target possibly trimmed)
  Surface source_aligned;        // source patch moved by icp.transform
  IcpResult icp;                 // p_target ≈ rotation * p_source + translation
  Parametrization source_param;  // flattening of the source patch (before alignment)
  Parametrization target_param;  // flattening of the target patch (of `target`)
  AlignResult aligned;           // the source parametrization deformed onto the target's
  PairValidation validation;
  PatchError error;
  std::optional<PatchMap> map;
  PairTimings timings;
  int attempts = 0;              // target extractions tried
  int icp_region_steps = 0;      // larger ICP regions whose motion was kept (see PairOptions)
  int anchor_stride = 1;         // every k-th source boundary vertex was anchored (step 4)
  uint32_t trimmed_target_triangles = 0;
  bool valid = false;
  std::string reason;            // why not valid ("" when valid)
};

// Matches the patch around `source_seed` on `source_mesh` to the patch around `target_seed`
// on `target_mesh`. An invalid pair is a normal outcome (valid == false, reason set); errors
// are reserved for bad arguments and internal failures. `*_excluded` are per-triangle
// exclusion flags as in extract_patch (may be empty).
StatusOr<PatchPair> match_patch_pair(const Surface& source_mesh, const PatchContext& source_ctx,
                                     const SurfacePoint& source_seed,
                                     const Surface& target_mesh, const PatchContext& target_ctx,
                                     const SurfacePoint& target_seed,
                                     const PairOptions& options = {},
                                     std::span<const uint8_t> source_excluded = {},
                                     std::span<const uint8_t> target_excluded = {});

}  // namespace mc::match
