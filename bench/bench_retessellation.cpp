// bench_retessellation: how far a corpus frame's tessellation is from its own surface, and
// whether the predictor can reuse one sampling of a surface for another when the motion is
// perfect. A frame of a corpus kind (corpus/fields.h) is extracted twice at the same resolution,
// the second time with the grid shifted by (0.5, 0.35, 0.15) voxels, and once at resolution
// 128. It prints the Hausdorff distances (match::grid_hausdorff, 16 intervals per triangle side,
// relative to the bounding-box diagonal) between the two samplings and from the first to the
// fine one, then predicts the shifted sampling from the first one's keyframe (the identity is
// the true motion) and prints what the planner reused and the payload against the keyframe.
// Where the samplings are farther apart than `--max-error`, no motion model can reuse the
// frame: the re-tessellation limit (spec/MATCHING.md "Blobs: the re-tessellation limit").
//
// Usage: bench_retessellation KIND RESOLUTION FRAME
#include <cstdio>
#include <cstdlib>
#include <string>

#include "codec/frame_predictor.h"
#include "codec/keyframe_codec.h"
#include "codec/predicted_frame.h"
#include "corpus/extract.h"
#include "corpus/fields.h"
#include "matcher/surface_distance.h"

namespace {

using namespace mc;

constexpr uint32_t kFineResolution = 128;
constexpr uint32_t kGridIntervals = 16;

StatusOr<Mesh> extract(corpus::Kind kind, uint32_t frame, uint32_t resolution, bool shifted) {
  const corpus::FrameField field = corpus::frame_field(kind, 1, frame);
  corpus::ExtractOptions options;
  options.resolution = resolution;
  options.jitter = shifted ? Eigen::Vector3d(0.5, 0.35, 0.15) : field.grid_jitter;
  return corpus::extract_surface(field.field, options);
}

StatusOr<double> distance_rel(const Mesh& a, const Mesh& b) {
  MC_ASSIGN_OR_RETURN(const double d,
                      match::grid_hausdorff(match::surface_from_arrays(a.positions, a.triangles),
                                            match::surface_from_arrays(b.positions, b.triangles),
                                            kGridIntervals, 0));
  return d / bounding_box(b).diagonal();
}

int run(corpus::Kind kind, uint32_t resolution, uint32_t frame) {
  auto first = extract(kind, frame, resolution, false);
  auto shifted = extract(kind, frame, resolution, true);
  auto fine = extract(kind, frame, kFineResolution, false);
  if (!first.ok() || !shifted.ok() || !fine.ok()) {
    std::fprintf(stderr, "bench_retessellation: extraction failed\n");
    return 1;
  }
  auto apart = distance_rel(*first, *shifted);
  auto from_fine = distance_rel(*first, *fine);
  if (!apart.ok() || !from_fine.ok()) return 1;
  std::printf(
      "%u and %u vertices; samplings apart %.3e, from resolution %u %.3e of the "
      "diagonal\n",
      unsigned(first->vertex_count()), unsigned(shifted->vertex_count()), *apart, kFineResolution,
      *from_fine);
  const KeyframeSettings settings;
  auto key = encode_keyframe(*first, settings);
  auto own_key = encode_keyframe(*shifted, settings);
  if (!key.ok() || !own_key.ok()) return 1;
  auto decoded = decode_keyframe(*key);
  if (!decoded.ok()) return 1;
  const DecodedFrame reference = keyframe_state(std::move(*decoded));
  MatcherPredictor predictor;
  auto plan = predictor.predict(reference, *shifted, settings, 0);
  if (!plan.ok()) {
    std::fprintf(stderr, "bench_retessellation: %s\n", plan.status().to_string().c_str());
    return 1;
  }
  const PredictorStats& s = predictor.last_stats();
  size_t bytes = 0;
  if (plan->has_value()) {
    auto payload = serialize_predicted_frame(**plan, reference.mesh);
    if (!payload.ok()) return 1;
    bytes = payload->size();
  }
  std::printf(
      "perfect motion: %u of %u reference triangles reused, predicted %zu bytes%s%s, "
      "its own keyframe %zu bytes\n",
      s.reused_triangles, unsigned(reference.mesh.triangle_count()), bytes,
      s.failure.empty() ? "" : ", ", s.failure.c_str(), own_key->size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: bench_retessellation KIND RESOLUTION FRAME\n");
    return 1;
  }
  auto kind = corpus::parse_kind(argv[1]);
  const long resolution = std::strtol(argv[2], nullptr, 10);
  const long frame = std::strtol(argv[3], nullptr, 10);
  if (!kind.ok() || resolution < long(corpus::kMinResolution) ||
      resolution > long(corpus::kMaxResolution) || frame < 0 || frame > 100000) {
    std::fprintf(stderr,
                 "bench_retessellation: KIND is a corpus kind, RESOLUTION %u-%u, FRAME >= 0\n",
                 corpus::kMinResolution, corpus::kMaxResolution);
    return 1;
  }
  return run(*kind, uint32_t(resolution), uint32_t(frame));
}
