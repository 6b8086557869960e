// The encoder side of predicted frames: which patches of the reference frame to reuse, and
// how to code the rest. Drives the matcher (matcher/global_match.h: thesis ch. 4-5 patch
// pairs with bijective maps, globally non-overlapping) from the decoder's reconstruction of
// the previous frame to the original new frame, then
//
//   1. labels the reference triangles of the matched patches and quantizes each patch's rigid
//      motion (codec/predicted_frame.h);
//   2. places every reused vertex at its bijective-map image on the new frame, coded as a
//      quantized residual along the rotated vertex normal (or as a vector where the normal
//      alone misses the surface by more than the tolerance); vertices still farther than
//      `max_error` from the new surface, folded triangles, and triangles that would make the
//      reused region non-manifold are dropped from the reuse, and the placement is redone
//      until nothing changes;
//   3. marks the new frame's triangles that the reused region covers (all three corners
//      within `max_error` of it and away from its boundary); the others are the remainder;
//   4. joins each boundary loop of the remainder to the boundary loop of the reused region it
//      faces with a zipper strip (advance on whichever loop gives the shorter new edge, as in
//      contour stitching, Fuchs, Kedem and Uselton, CACM 1977, greedy form);
//   5. codes remainder + strip as one Draco mesh whose strip vertices on the reused side are
//      welded to reused vertices (so the decoded frame has no crack at the seam).
//
// A loop that faces no loop or several is not zipped: the reused component at fault is dropped
// and the plan redone, a bounded number of times; failing that, no prediction (a keyframe).
#pragma once

#include <optional>
#include <string>

#include "codec/encoder.h"
#include "matcher/global_match.h"

namespace mc {

struct PredictorOptions {
  // --max-error: largest distance, relative to the new frame's bounding-box diagonal, of a
  // reused vertex from the new surface and of a covered new vertex from the reused region.
  double max_error = 5e-4;
  match::MatchOptions match;  // seeding defaults to kIdentity (consecutive frames)
  uint32_t min_component_triangles = 32;  // smaller reused components are not worth a seam
  int max_rounds = 6;                    // plans tried (the last drops whole components)
  PredictorOptions() { match.seeding = match::Seeding::kIdentity; }
};

// What the last predict() call did (for reports and tests).
struct PredictorStats {
  uint32_t matched_patches = 0;      // patches the matcher returned
  uint32_t reused_triangles = 0;     // reference triangles finally reused
  uint32_t dropped_vertices = 0;     // reused vertices dropped for the error bound
  uint32_t dropped_folds = 0;        // reused triangles dropped because they fold
  uint32_t dropped_topology = 0;     // ... to keep the reused region manifold, away from the
                                     // reference's own boundary, in components large enough
  uint32_t dropped_seam = 0;         // ... around loops that could not be zipped
  uint32_t matched_triangles = 0;    // reference triangles in matched patches
  uint32_t remainder_triangles = 0;  // new-frame triangles coded in the remainder
  uint32_t seam_triangles = 0;
  uint32_t rounds = 0;
  double match_seconds = 0.0, plan_seconds = 0.0;
  std::string failure;  // why nothing is predicted ("" when a plan was made)
};

class MatcherPredictor : public FramePredictor {
 public:
  explicit MatcherPredictor(PredictorOptions options = {}) : options_(std::move(options)) {}
  StatusOr<std::optional<PredictedFrame>> predict(const DecodedFrame& reference,
                                                  const Mesh& frame,
                                                  const KeyframeSettings& settings) override;
  std::string settings_json() const override;
  const PredictorStats& last_stats() const { return stats_; }

 private:
  PredictorOptions options_;
  PredictorStats stats_;
};

}  // namespace mc
