// mcenc: encodes a sequence of mesh frames into one .mcs stream and reports its size against
// the raw input and against per-frame Draco at the same settings (README.md, "mcenc").
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "codec/encoder.h"
#include "codec/frame_source.h"
#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "matcher/preprocess.h"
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
  double fps = 0.0;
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

void print_summary(const nlohmann::json& totals, const nlohmann::json& defects) {
  std::printf("\n%-8s %10s %10s %12s %10s %10s %12s\n", "frames", "vertices", "triangles",
              "bytes out", "bits/vert", "vs raw", "vs Draco");
  std::printf("%-8llu %10llu %10llu %12llu %10.2f %9.2fx %11.3fx\n",
              totals["frames"].get<unsigned long long>(),
              totals["vertices"].get<unsigned long long>(),
              totals["triangles"].get<unsigned long long>(),
              totals["bytes"].get<unsigned long long>(), totals["bits_per_vertex"].get<double>(),
              totals["ratio_raw"].get<double>(), totals["ratio_draco"].get<double>());
  std::printf("per-frame Draco at the same qp/cl: %llu bytes; container overhead %.2f%%\n",
              totals["draco_bytes"].get<unsigned long long>(),
              totals["overhead_percent"].get<double>());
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
  if (o.fps < 0) return invalid_argument("--fps must be positive");
  if (o.fps > 0) {  // store as a rational with millihertz precision
    eo.frame_rate_num = uint32_t(o.fps * 1000.0 + 0.5);
    eo.frame_rate_den = 1000;
  }
  MC_ASSIGN_OR_RETURN(fmt::AtomicFileSink sink, fmt::AtomicFileSink::create(o.output));
  MC_ASSIGN_OR_RETURN(Encoder encoder, Encoder::create(&sink, eo));

  nlohmann::json frames = nlohmann::json::array(), defects_total = nlohmann::json::object();
  uint64_t vertices = 0, triangles = 0, draco_bytes = 0, raw_bytes = 0;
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
    frames.push_back({{"index", stats.index},
                      {"file", files[i]},
                      {"type", "key"},
                      {"vertices", stats.vertices},
                      {"triangles", stats.triangles},
                      {"decoded_vertices", stats.decoded_vertices},
                      {"decoded_triangles", stats.decoded_triangles},
                      {"bytes", stats.bytes},
                      {"draco_bytes", stats.draco_bytes},
                      {"encode_ms", stats.encode_seconds * 1e3},
                      {"defects", defects},
                      {"warnings", read_report.warnings}});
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
       draco_bytes ? 100.0 * (double(bytes) - double(draco_bytes)) / double(draco_bytes) : 0.0}};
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
  app.add_option("--fps", o.fps, "frame rate stored in the stream (default: unknown)");
  app.add_option("--report", o.report, "write a JSON report (per frame and totals)");
  app.add_flag("-q,--quiet", o.quiet, "no summary table");
  return run_tool(kTool, app, argc, argv, [&] { return run(o); });
}
