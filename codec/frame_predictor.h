// The encoder side of predicted frames: which patches of the reference frame to reuse, and
// how to code the rest. Patches come from two sources (spec/MATCHING.md "Reuse in the
// codec"): each connected component of the decoder's reconstruction of the previous frame
// aligned whole to the original new frame by ICP from the identity (split into ICP regions
// where one motion does not fit; where that leaves a remainder, once more with the images of
// the deforming components' non-rigid fit, matcher/nonrigid_fit.h), and, where those leave a
// remainder, the matcher (matcher/global_match.h: thesis ch. 4-5 patch pairs with bijective
// maps, globally non-overlapping); the smallest payload wins, and a later source's plan gives
// up once its remainder alone is as large as it. For each source the planner
//
//   1. labels the reference triangles of the patches and quantizes each patch's rigid
//      motion (codec/predicted_frame.h);
//   2. finds each reused vertex's image on the new frame (the bijective map's, or the closest
//      point to its moved or fitted position); a patch codes no residuals to begin with (the
//      rigid motion alone), or vectors to the images where many of its vertices lie beyond
//      the tolerance and their normals miss the surface; vertices whose image is beyond the
//      tolerance along the normal, folded triangles, and triangles that would make the reused
//      region non-manifold are dropped from the reuse, and this is redone until nothing
//      changes; then fits normal offsets of the vertices beyond the tolerance and the rings
//      around them by two-sided least squares with a dead zone (a row within 0.7x the bound
//      pulls nothing, so offsets stay zero where the bound does not need them; a patch with a
//      nonzero offset codes normal residuals, a vector-coded one adds the offset along the new
//      frame's normal to its vectors), and takes for each fitted normal offset the integer
//      nearest to the decoder's prediction within `residual_slack` steps of its fitted value
//      (capped where the fit leaves little room under the bound);
//   3. marks the new frame's triangles that the reused region covers (all three corners
//      within `max_error` of it and away from its boundary); the others are the remainder;
//      new-frame vertices inside the reused region's footprint that are farther (up to 3x the
//      bound) become split targets first: the reused triangle under each is split with a
//      vertex on the new frame (format 1.8, codec/reuse_split.h), at most 4 passes;
//   4. snaps every remainder vertex on a seam onto its nearest reused boundary vertex, keeping
//      the targets monotone along each remainder loop (a step forward along the reused loop
//      collapses the remainder edge instead), and closes the polygons left between the two
//      boundaries by ear clipping (any number of loops on either side; no loop pairing). The
//      reused region has no chord (an interior edge between two boundary vertices). A seam
//      whose planned frame would have an edge not met once each way, or a vertex with two
//      fans, loses the reuse around the trouble and is planned again (max_seam_repairs times
//      without spending a round);
//   5. splits the seam triangles that lie more than 0.95x the bound off the new frame (corners
//      on the surface, middles across high curvature) with new vertices on the new frame, at
//      the middle of an edge that no reused triangle has, or at the centroid;
//      codes remainder + strip as one Draco mesh whose strip vertices on the reused side are
//      welded to reused vertices (so the decoded frame has no crack at the seam): by position
//      (format 1.3: the strip vertices at the reused vertices' decoded positions, which the
//      decoder's weld rule finds again) where a trial decode shows that the rule gives back
//      exactly these welds, else by a weld attribute (codec/predicted_frame.h); leaves the
//      fill to the decoder's fill rule where that gives it back (format 1.4), and codes the
//      triangles with a welded corner as a strip against the decoded vertices where that is
//      smaller (format 1.5, codec/seam_strip.h);
//   6. decodes the plan and measures its Hausdorff distance to the new frame (samples, a grid
//      on every triangle of both, and on the triangles near the bound a finer grid climbed to
//      its peaks): above 0.99x `max_error` (the measure is still a sample), the residuals
//      around the far places (found by the same measure) are rounded again, then the places
//      inside the reused region within 3x the bound are split (as in step 3, at most 4 passes)
//      and the reuse around the others is dropped, and the frame planned again (a bounded number of rounds, the
//      first ones dropping only around places above 0.95x the bound, twice as many rings deep
//      where a place comes back near an earlier drop; a plan that failed
//      within 1.5x the bound is planned once more dropping above 0.7x from the start; then no
//      prediction). A plan whose remainder alone grows as large as the keyframe (the encoder
//      passes its size) stops there: the encoder would not use it.
//
// A remainder vertex too far from every reused boundary vertex (an island of the remainder
// inside the reused region) gets a hole cut above it and the plan is redone, a bounded number
// of times; failing that, no prediction (a keyframe).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "codec/encoder.h"
#include "matcher/global_match.h"

namespace mc {

struct PredictorOptions {
  // --max-error: the largest Hausdorff distance between a predicted frame as decoded and the
  // original frame, relative to the original's bounding-box diagonal. A predicted frame that
  // would exceed it is not made (the encoder writes a keyframe). Within the plan, reused
  // vertices stay within half of it of the new surface and covered new vertices within it of
  // the reused region.
  double max_error = 1e-3;
  match::MatchOptions match;  // seeding defaults to kIdentity (consecutive frames)
  uint32_t min_component_triangles = 32;  // smaller reused components are not worth a seam
  int fit_iterations = 4;  // Gauss-Newton steps fitting reused vertices to the new frame
  // Rate-distortion choice of the normal residuals of the vertices the fit moved: each may be
  // any integer within this many quantization steps of its fitted offset, and the one nearest
  // to the decoder's prediction is taken (0.5: plain rounding; the vertices the fit left at
  // zero are always rounded). Where the decoded frame would then exceed the bound, the
  // residuals around the place go back to rounding (and the fit there tightens) before any
  // reuse is dropped. Measured on static, rigid and tvmc-collision (spec/MATCHING.md, "Reuse
  // in the codec", "Dead zone"): 1.5.
  double residual_slack = 1.5;
  int max_rounds = 6;                    // plans tried (the last drops whole components)
  int max_seam_repairs = 10;  // seams that could not be closed, planned again without a round
  // Plans redone after dropping the reuse under the seam's folds (reused_under_folds), without
  // a round; each fix can uncover another fold further along (tvmc-collision frame 25 from a
  // keyframe of 24 takes 33: after 24, 0.11% of its area faced away; `blobs` frame 1 takes 24).
  // Folds left after them lose the reuse around them as a seam that cannot be closed. The
  // default streams of static30, rigid30, blobs48 and tvmc-collision need no more than 24
  // (spec/MATCHING.md "Folds").
  int max_fold_fixes = 96;
  // Patch sources. Components: each connected component of the reference, aligned whole by
  // ICP from the identity (the small-motion fast path). Matcher: match_meshes' patches, tried
  // when component reuse leaves a remainder; the smaller payload wins.
  bool component_reuse = true;
  bool matcher_reuse = true;
  // Where a component that one motion does not fit leaves a remainder with its regions' rigid
  // images, it is planned once more with the images of its non-rigid fit
  // (matcher/nonrigid_fit.h; components of up to 100,000 vertices); the smallest payload wins.
  // Since the splits of format 1.8 it pays on some sequences and not on others (session 23:
  // tvmc-collision 103,474 bytes with it, 103,525 without, in 1.5x the time; blobs48 116,432
  // against 110,897, in 1.9x the CPU time; 6 frames of 30k-vertex blobs 105,595 against
  // 121,681, in 1,157 s with session 22's encoder against 185 s; spec/MATCHING.md "Non-rigid
  // images"). On by default: the smaller streams first.
  bool deformed_reuse = true;
  // A frame with the previous input frame's triangles is coded first by the exact vertex
  // correspondence (codec/same_connectivity.h); the sources above only when that fails.
  bool same_connectivity = true;
  // The remainder triangles that touch the reused region are coded as a strip against the
  // decoded vertices (format 1.5, codec/seam_strip.h) where that makes the payload smaller.
  bool coded_strip = true;
  // Where the decoded frame stays too far from the new frame inside the reused region, a
  // reused edge or triangle is split with a vertex moved onto the new surface (format 1.8,
  // codec/reuse_split.h) before the reuse there is dropped.
  bool reuse_splits = true;
  PredictorOptions() { match.seeding = match::Seeding::kIdentity; }
};

// The patch sources by the names of mcenc's and mcbench's --patches: "auto" (same connectivity,
// then components, then the matcher), "components" or "matcher". kInvalidArgument for another.
Status set_patch_sources(std::string_view name, PredictorOptions& options);

// What the last predict() call did (for reports and tests).
struct PredictorStats {
  uint32_t matched_patches = 0;      // patches the matcher returned
  uint32_t reused_triangles = 0;     // reference triangles finally reused
  uint32_t dropped_vertices = 0;     // reused vertices dropped for the error bound
  uint32_t dropped_folds = 0;        // reused triangles dropped because they fold, or under a
                                     // seam triangle that folds
  uint32_t dropped_topology = 0;     // ... to keep the reused region manifold, away from the
                                     // reference's own boundary, in components large enough
  uint32_t dropped_seam = 0;         // ... around loops that could not be zipped
  uint32_t matched_triangles = 0;    // reference triangles in matched patches
  uint32_t remainder_triangles = 0;  // new-frame triangles coded in the remainder
  uint32_t seam_triangles = 0;
  uint32_t seam_splits = 0;          // new vertices splitting seam triangles off the surface
  uint32_t reuse_splits = 0;         // new vertices splitting reused triangles (format 1.8)
  bool derived_fill = false;         // the fill is left to the decoder's fill rule (format 1.4)
  uint32_t strip_triangles = 0;      // remainder triangles coded as the strip (format 1.5)
  uint32_t rounds = 0;
  double hausdorff_rel = 0.0;  // of the decoded predicted frame (when one was planned)
  double match_seconds = 0.0, plan_seconds = 0.0;
  std::string failure;  // why nothing is predicted ("" when a plan was made)
  // Why the components' plan failed when the matcher was tried after it ("" when they planned
  // or only one source ran); `failure` is then the matcher's.
  std::string component_failure;
  std::string source;  // the patches of the plan (or of the last attempt): "components",
                       // "deformed components", "matcher" or "same connectivity"
};

class MatcherPredictor : public FramePredictor {
 public:
  explicit MatcherPredictor(PredictorOptions options = {}) : options_(std::move(options)) {}
  StatusOr<std::optional<PredictedFrame>> predict(const DecodedFrame& reference,
                                                  const Mesh& frame,
                                                  const KeyframeSettings& settings,
                                                  uint64_t useful_below,
                                                  const Mesh* reference_input = nullptr) override;
  std::string settings_json() const override;
  const PredictorStats& last_stats() const { return stats_; }

 private:
  PredictorOptions options_;
  PredictorStats stats_;
};

}  // namespace mc
