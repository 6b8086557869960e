// mcenc: encodes a sequence of mesh frames into one .mcs stream (keyframes and predicted
// frames that reuse matched patches of the previous decoded frame) and reports, per frame,
// its size against per-frame Draco at the same settings, the area rebuilt from reused
// patches, and the decoded frame's error against the original (README.md, "mcenc").
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "codec/encoder.h"
#include "codec/frame_predictor.h"
#include "codec/frame_source.h"
#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "matcher/preprocess.h"
#include "matcher/surface_distance.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

constexpr const char* kTool = "mcenc";

struct Options {
  std::vector<std::string> inputs;
  std::string output;
  std::string report;
  int qp = 11;
  int cl = 7;
  bool intra = false;
  uint32_t gop = 30;
  double predicted_limit = EncoderOptions().predicted_limit;
  double max_error = PredictorOptions().max_error;
  double residual_slack = PredictorOptions().residual_slack;
  std::string seeding = "identity";
  std::string patches = "auto";
  bool errors = true;
  bool strip = true;
  bool splits = true;
  bool deformed = true;
  double fps = 0.0;
  int threads = 0;
  bool quiet = false;
};

// What the preprocessing analysis (thesis ch. 2) found in one frame. The codec codes the
// frame as read; these counts tell the user what the matcher will have to skip.
nlohmann::json defect_json(const match::PreprocessResult& p) {
  uint64_t nonmanifold_edges = 0, isolated = 0, nonmanifold_vertices = 0, inconsistent = 0,
           boundary = 0;
  for (const match::ManifoldReport& c : p.components) {
    nonmanifold_edges += c.nonmanifold_edges;
    isolated += c.isolated_triangles;
    nonmanifold_vertices += c.nonmanifold_vertices;
    inconsistent += c.inconsistent_edges;
    boundary += c.boundary_edges;
  }
  return {{"components", p.components.size()},
          {"welded_vertices", p.welded_vertices},
          {"degenerate_triangles", p.degenerate_triangles},
          {"duplicate_triangles", p.duplicate_triangles},
          {"nonmanifold_edges", nonmanifold_edges},
          {"isolated_triangles", isolated},
          {"nonmanifold_vertices", nonmanifold_vertices},
          {"inconsistent_edges", inconsistent},
          {"boundary_edges", boundary}};
}

void add_defects(nlohmann::json& total, const nlohmann::json& frame) {
  for (auto it = frame.begin(); it != frame.end(); ++it)
    total[it.key()] = total.value(it.key(), uint64_t(0)) + it.value().get<uint64_t>();
}

// The decoded frame against the original: Hausdorff and RMS relative to the original's
// bounding-box diagonal (both directions), D1/D2 PSNR with the diagonal as peak.
StatusOr<nlohmann::json> error_json(const Mesh& original, const Mesh& decoded, int threads) {
  if (original.empty() || decoded.empty()) return nlohmann::json::object();
  const double diag = bounding_box(original).diagonal();
  auto a = match::surface_from_arrays(original.positions, original.triangles);
  auto b = match::surface_from_arrays(decoded.positions, decoded.triangles);
  match::SamplingOptions so;
  so.samples = 10000;
  so.threads = threads;
  MC_ASSIGN_OR_RETURN(match::SurfaceDistance d, match::surface_distance(a, b, diag, so));
  auto finite = [](double x) { return std::isfinite(x) ? x : 999.0; };
  return nlohmann::json{{"hausdorff_rel", d.hausdorff / diag},
                        {"rms_rel", d.rms / diag},
                        {"d1_psnr", finite(d.d1_psnr)},
                        {"d2_psnr", finite(d.d2_psnr)}};
}

void print_summary(const nlohmann::json& totals, const nlohmann::json& defects) {
  std::printf("\n%-8s %10s %10s %12s %10s %10s %12s\n", "frames", "vertices", "triangles",
              "bytes out", "bits/vert", "vs raw", "vs Draco");
  std::printf("%-8llu %10llu %10llu %12llu %10.2f %9.2fx %11.3fx\n",
              totals["frames"].get<unsigned long long>(),
              totals["vertices"].get<unsigned long long>(),
              totals["triangles"].get<unsigned long long>(),
              totals["bytes"].get<unsigned long long>(), totals["bits_per_vertex"].get<double>(),
              totals["ratio_raw"].get<double>(), totals["ratio_draco"].get<double>());
  std::printf("per-frame Draco at the same qp/cl: %llu bytes; saving %.1f%%\n",
              totals["draco_bytes"].get<unsigned long long>(),
              totals["savings_percent"].get<double>());
  std::printf("keyframes %llu, predicted %llu; mean matched area of predicted frames %.1f%%\n",
              totals["keyframes"].get<unsigned long long>(),
              totals["predicted_frames"].get<unsigned long long>(),
              100.0 * totals["mean_matched_area"].get<double>());
  if (totals.contains("max_hausdorff_rel"))
    std::printf("decoded error: max Hausdorff %.3g, mean RMS %.3g of the diagonal\n",
                totals["max_hausdorff_rel"].get<double>(), totals["mean_rms_rel"].get<double>());
  std::printf("input defects (reported, all geometry coded):");
  for (auto it = defects.begin(); it != defects.end(); ++it)
    if (it.key() != "components") std::printf(" %s=%llu", it.key().c_str(),
                                              it.value().get<unsigned long long>());
  std::printf("\n");
}

Status run(const Options& o) {
  MC_ASSIGN_OR_RETURN(std::vector<std::string> files, expand_frame_inputs(o.inputs));
  EncoderOptions eo;
  eo.keyframe = {o.qp, o.cl};
  eo.intra = o.intra;
  eo.gop = o.gop;
  eo.predicted_limit = o.predicted_limit;
  if (!(o.max_error > 0.0)) return invalid_argument("--max-error must be positive");
  PredictorOptions po;
  po.max_error = o.max_error;
  if (!(o.residual_slack >= 0.5 && o.residual_slack <= 8.0))
    return invalid_argument("--residual-slack must lie in [0.5, 8]");
  po.residual_slack = o.residual_slack;
  if (o.threads < 0 || o.threads > 256) return invalid_argument("--threads must be in 0..256");
  po.match.threads = o.threads;
  if (o.seeding == "identity") po.match.seeding = match::Seeding::kIdentity;
  else if (o.seeding == "descriptors") po.match.seeding = match::Seeding::kDescriptors;
  else return invalid_argument("--seeding must be identity or descriptors");
  MC_RETURN_IF_ERROR(set_patch_sources(o.patches, po));
  po.coded_strip = o.strip;
  po.reuse_splits = o.splits;
  po.deformed_reuse = o.deformed;
  MatcherPredictor predictor(po);
  if (!o.intra) eo.predictor = &predictor;
  if (o.fps < 0) return invalid_argument("--fps must be positive");
  if (o.fps > 0) {  // store as a rational with millihertz precision
    eo.frame_rate_num = uint32_t(o.fps * 1000.0 + 0.5);
    eo.frame_rate_den = 1000;
  }
  MC_ASSIGN_OR_RETURN(fmt::AtomicFileSink sink, fmt::AtomicFileSink::create(o.output));
  MC_ASSIGN_OR_RETURN(Encoder encoder, Encoder::create(&sink, eo));

  nlohmann::json frames = nlohmann::json::array(), defects_total = nlohmann::json::object();
  uint64_t vertices = 0, triangles = 0, draco_bytes = 0, raw_bytes = 0, keyframes = 0;
  double matched_area_sum = 0, max_hausdorff = 0, rms_sum = 0;
  Progress progress(kTool, files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    ReadReport read_report;
    MC_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(files[i], &read_report));
    MC_ASSIGN_OR_RETURN(match::PreprocessResult pre,
                        match::preprocess(mesh.positions, mesh.triangles));
    FrameStats stats;
    Status added = encoder.add_frame(mesh, &stats);
    if (!added.ok()) return added.with_context(files[i]);
    const nlohmann::json defects = defect_json(pre);
    add_defects(defects_total, defects);
    vertices += stats.vertices;
    triangles += stats.triangles;
    draco_bytes += stats.draco_bytes;
    raw_bytes += 12ull * stats.vertices + 12ull * stats.triangles;
    const bool key = stats.type == fmt::FrameType::kKeyframe;
    keyframes += key;
    if (!key) matched_area_sum += stats.reused_area_fraction;
    nlohmann::json frame = {{"index", stats.index},
                      {"file", files[i]},
                      {"type", key ? "key" : "predicted"},
                      {"matched_area", stats.reused_area_fraction},
                      {"vertices", stats.vertices},
                      {"triangles", stats.triangles},
                      {"decoded_vertices", stats.decoded_vertices},
                      {"decoded_triangles", stats.decoded_triangles},
                      {"bytes", stats.bytes},
                      {"draco_bytes", stats.draco_bytes},
                      {"savings", stats.draco_bytes
                                      ? 1.0 - double(stats.bytes) / double(stats.draco_bytes)
                                      : 0.0},
                      {"patches", stats.patches},
                      {"reused_triangles", stats.reused_triangles},
                      {"remainder_bytes", stats.remainder_bytes},
                      {"strip_bytes", stats.strip_bytes},
                      {"weld_radius", stats.weld_radius},
                      {"weld_exceptions", stats.weld_exceptions},
                      {"encode_ms", stats.encode_seconds * 1e3},
                      {"defects", defects},
                      {"warnings", read_report.warnings}};
    if (key) frame["keyframe_reason"] = stats.keyframe_reason;
    frame["predicted_bytes"] = stats.predicted_bytes;
    // The predictor ran for every predicted frame and for keyframes it could not (or did not
    // usefully) plan; a "gop" or "first" keyframe's predictor stats are the previous frame's.
    if (!key || stats.predicted_bytes > 0 || stats.keyframe_reason == "no reuse") {
      const PredictorStats& ps = predictor.last_stats();
      frame["predictor"] = {{"source", ps.source},
                            {"matched_patches", ps.matched_patches},
                            {"dropped_vertices", ps.dropped_vertices},
                            {"matched_triangles", ps.matched_triangles},
                            {"dropped_folds", ps.dropped_folds},
                            {"dropped_topology", ps.dropped_topology},
                            {"dropped_seam", ps.dropped_seam},
                            {"remainder_triangles", ps.remainder_triangles},
                            {"seam_triangles", ps.seam_triangles},
                            {"seam_splits", ps.seam_splits},
                            {"reuse_splits", ps.reuse_splits},
                            {"derived_fill", ps.derived_fill},
                            {"strip_triangles", ps.strip_triangles},
                            {"reused_triangles", ps.reused_triangles},
                            {"rounds", ps.rounds},
                            {"planned_hausdorff_rel", ps.hausdorff_rel},
                            {"match_ms", ps.match_seconds * 1e3},
                            {"plan_ms", ps.plan_seconds * 1e3}};
      if (!ps.failure.empty()) frame["predictor_failure"] = ps.failure;
      if (!ps.component_failure.empty())
        frame["predictor_failure_components"] = ps.component_failure;
    }
    if (o.errors) {
      MC_ASSIGN_OR_RETURN(nlohmann::json err, error_json(mesh, encoder.last_decoded(), o.threads));
      if (err.contains("hausdorff_rel")) {
        max_hausdorff = std::max(max_hausdorff, err["hausdorff_rel"].get<double>());
        rms_sum += err["rms_rel"].get<double>();
      }
      frame["error"] = err;
    }
    frames.push_back(std::move(frame));
    progress.update(i + 1);
  }
  MC_RETURN_IF_ERROR(encoder.finish());
  const uint64_t bytes = sink.size();
  MC_RETURN_IF_ERROR(sink.commit());

  const double safe_bytes = double(bytes ? bytes : 1);
  nlohmann::json totals = {
      {"frames", files.size()},
      {"vertices", vertices},
      {"triangles", triangles},
      {"bytes", bytes},
      {"draco_bytes", draco_bytes},
      {"raw_bytes", raw_bytes},
      {"bits_per_vertex", vertices ? 8.0 * double(bytes) / double(vertices) : 0.0},
      {"ratio_raw", double(raw_bytes) / safe_bytes},
      {"ratio_draco", double(draco_bytes) / safe_bytes},
      {"overhead_percent",
       draco_bytes ? 100.0 * (double(bytes) - double(draco_bytes)) / double(draco_bytes) : 0.0},
      {"savings_percent",
       draco_bytes ? 100.0 * (1.0 - double(bytes) / double(draco_bytes)) : 0.0},
      {"keyframes", keyframes},
      {"predicted_frames", files.size() - keyframes},
      {"mean_matched_area",
       files.size() > keyframes ? matched_area_sum / double(files.size() - keyframes) : 0.0}};
  if (o.errors) {
    totals["max_hausdorff_rel"] = max_hausdorff;
    totals["mean_rms_rel"] = files.empty() ? 0.0 : rms_sum / double(files.size());
  }
  if (!o.report.empty()) {
    nlohmann::json report = {{"tool", kTool},
                             {"encoder", encoder_name()},
                             {"output", o.output},
                             {"settings", nlohmann::json::parse(encoder_settings_json(eo))},
                             {"frames", frames},
                             {"defects", defects_total},
                             {"totals", totals}};
    const std::string text = report.dump(2) + "\n";
    MC_RETURN_IF_ERROR(fmt::write_file_atomic(o.report, text));
  }
  if (!o.quiet) print_summary(totals, defects_total);
  return Status();
}

}  // namespace
}  // namespace mc::tools

int main(int argc, char** argv) {
  using namespace mc::tools;
  Options o;
  CLI::App app{"mcenc: encode mesh frames (OBJ, PLY, STL, glTF/GLB) into a .mcs stream"};
  app.add_option("inputs", o.inputs,
                 "frames: a directory, a glob, a printf pattern (frame_%04d.obj) or files")
      ->required();
  app.add_option("-o,--output", o.output, "output .mcs file")->required();
  app.add_option("--qp", o.qp, "position quantization bits (1-30)")->capture_default_str();
  app.add_option("--cl", o.cl, "Draco compression level (0-10)")->capture_default_str();
  app.add_flag("--intra", o.intra, "code every frame as a keyframe");
  app.add_option("--gop", o.gop, "longest keyframe interval in frames (>= 1)")
      ->capture_default_str();
  app.add_option("--predicted-limit", o.predicted_limit,
                 "write a predicted frame only when it is smaller than this fraction of its "
                 "keyframe (0-1]")
      ->capture_default_str();
  app.add_option("--max-error", o.max_error,
                 "largest error of reused geometry, relative to the bounding-box diagonal")
      ->capture_default_str();
  app.add_option("--residual-slack", o.residual_slack,
                 "fitted residuals may be this many quantization steps off their fitted value "
                 "to cost fewer bits (0.5: rounding; 0.5-8)")
      ->capture_default_str();
  app.add_option("--seeding", o.seeding,
                 "patch seeds: identity (consecutive frames, fast) or descriptors (thesis ch. 3)")
      ->capture_default_str();
  app.add_option("--patches", o.patches,
                 "patch sources: components (whole components by ICP), matcher (global "
                 "matching, ch. 4-5) or auto (components, then the matcher where they leave a "
                 "remainder)")
      ->capture_default_str();
  app.add_flag("!--no-strip", o.strip,
               "keep the seam strip in the Draco remainder (no format 1.5 strip)");
  app.add_flag("!--no-splits", o.splits,
               "drop the reuse where it stays too far from the new frame instead of splitting "
               "reused triangles there (no format 1.8 splits)");
  app.add_flag("--deformed,!--no-deformed", o.deformed,
               "--deformed (the default) also plans a deforming component from its non-rigid "
               "fit; --no-deformed does not (much faster encoding of deforming surfaces; larger "
               "or smaller streams, see the README)");
  app.add_flag("!--no-errors", o.errors, "skip measuring each decoded frame's error");
  app.add_option("--fps", o.fps, "frame rate stored in the stream (default: unknown)");
  app.add_option("--threads", o.threads,
                 "worker threads (0: all cores); the stream does not depend on it")
      ->capture_default_str();
  app.add_option("--report", o.report, "write a JSON report (per frame and totals)");
  app.add_flag("-q,--quiet", o.quiet, "no summary table");
  return run_tool(kTool, app, argc, argv, [&] { return run(o); });
}
