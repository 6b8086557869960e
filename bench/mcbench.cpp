// mcbench: the codec against per-frame Draco on a list of sequences. For each sequence it
// encodes and decodes in memory through the codec API (codec/encoder.h, codec/decoder.h),
// measures the decoded error against the original frames with exact surface distances
// (matcher/surface_distance.h: Hausdorff and RMS relative to each frame's bounding-box
// diagonal, D1/D2 PSNR with that diagonal as peak), and measures per-frame Draco
// (codec/keyframe_codec.h) in the same run: its size at the codec's qp, its decode time, and
// its size-versus-RMS curve over integer qps. The "ratio at equal error" reads that curve at
// our RMS, interpolating log(bytes) linearly in log(RMS) between the two bracketing qps (the
// piecewise-linear variant of Bjontegaard's BD-rate, VCEG-M33, 2001), so a codec cannot buy
// size with error.
//   mcbench [--qp 11] [--cl 7] [--ref-qp-min 6] [--ref-qp-max 16] [--samples 10000] [--grid 0]
//           [--timing-repeats 5] [--json FILE] SEQUENCE...  (SEQUENCE: [name=]dir, glob, pattern)
// Decode times are the fastest of --timing-repeats runs (in memory, frames kept), encode
// times one run; the codec's encode time includes its closed-loop decode. --grid N also
// measures the codec's Hausdorff distance on a grid of N intervals per side on every triangle
// of each frame and its original (match::grid_hausdorff()): random samples miss the peaks
// inside triangles (spec/MATCHING.md "Peaks between the coarse grid's points").
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/equal_error.h"
#include "codec/decoder.h"
#include "codec/encoder.h"
#include "codec/frame_predictor.h"
#include "codec/frame_source.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh_io.h"
#include "format/byte_io.h"
#include "matcher/manifold.h"
#include "matcher/surface_distance.h"

namespace mc {
namespace {

using bench::EqualError;

struct Options {
  int qp = 11, cl = 7, ref_qp_min = 6, ref_qp_max = 16;
  uint32_t samples = 10000;
  uint32_t grid = 0;       // --grid: intervals per side of the codec's grid Hausdorff (0: off)
  int timing_repeats = 5;  // decode times are the fastest of this many runs
  bool intra = false;      // keyframes only (format 1.0); else predicted frames too
  uint32_t gop = 30;
  double max_error = 1e-3;
  double residual_slack = mc::PredictorOptions().residual_slack;
  bool strip = true;  // the coded strip (format 1.5)
  std::string patches = "auto";  // as mcenc's --patches
  bool deformed = true;          // as mcenc's --deformed / --no-deformed
  std::string json_path;
  std::vector<std::string> sequences;
};

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

match::Surface to_surface(const Mesh& m) {
  return match::surface_from_arrays(m.positions, m.triangles);
}

// One sequence's frames, and what the error measures need of each original frame.
struct Sequence {
  std::string name;
  std::vector<Mesh> frames;
  std::vector<match::SurfaceIndex> indices;
  std::vector<double> diagonals;
};

// Errors of a reconstruction of every frame, relative to each original frame's diagonal.
struct SequenceError {
  double hausdorff = 0;  // max over frames
  double rms = 0;        // sqrt(mean over frames of rms^2)
  double d1_psnr = 0, d2_psnr = 0;  // mean over frames (inf when a frame is exact)
};

StatusOr<SequenceError> measure_error(const Sequence& seq, const std::vector<Mesh>& decoded,
                                      uint32_t samples) {
  SequenceError e;
  double rms_sq = 0;
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    match::SamplingOptions o;
    o.samples = samples;
    o.seed = 1000 + f;
    MC_ASSIGN_OR_RETURN(match::SurfaceIndex index,
                        match::SurfaceIndex::build(to_surface(decoded[f]), o));
    MC_ASSIGN_OR_RETURN(match::SurfaceDistance d,
                        match::surface_distance(seq.indices[f], index, seq.diagonals[f]));
    e.hausdorff = std::max(e.hausdorff, d.hausdorff / seq.diagonals[f]);
    rms_sq += (d.rms / seq.diagonals[f]) * (d.rms / seq.diagonals[f]);
    e.d1_psnr += d.d1_psnr;
    e.d2_psnr += d.d2_psnr;
  }
  const double n = double(seq.frames.size());
  e.rms = std::sqrt(rms_sq / n);
  e.d1_psnr /= n;
  e.d2_psnr /= n;
  return e;
}

StatusOr<Sequence> load_sequence(const std::string& spec, uint32_t samples) {
  Sequence seq;
  std::string path = spec;
  if (const size_t eq = spec.find('='); eq != std::string::npos) {
    seq.name = spec.substr(0, eq);
    path = spec.substr(eq + 1);
  } else {
    seq.name = path;
  }
  MC_ASSIGN_OR_RETURN(std::vector<std::string> files, expand_frame_inputs({path}));
  if (files.empty()) return invalid_argument(spec + ": no frames");
  for (size_t f = 0; f < files.size(); ++f) {
    MC_ASSIGN_OR_RETURN(Mesh m, read_mesh(files[f]));
    match::SamplingOptions o;
    o.samples = samples;
    o.seed = f + 1;
    MC_ASSIGN_OR_RETURN(match::SurfaceIndex index, match::SurfaceIndex::build(to_surface(m), o));
    seq.indices.push_back(std::move(index));
    seq.diagonals.push_back(bounding_box(m).diagonal());
    seq.frames.push_back(std::move(m));
  }
  return seq;
}

// Frame and topology statistics of the input.
struct InputStats {
  uint32_t frames = 0;
  uint64_t vertices = 0, triangles = 0, min_vertices = 0, max_vertices = 0;
  uint32_t min_components = 0, max_components = 0;
  uint32_t connectivity_changes = 0;  // consecutive pairs whose triangle lists differ
  uint32_t closed_manifold_frames = 0;
};

InputStats input_stats(const Sequence& seq) {
  InputStats s;
  s.min_vertices = std::numeric_limits<uint64_t>::max();
  s.min_components = std::numeric_limits<uint32_t>::max();
  s.frames = uint32_t(seq.frames.size());
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    const Mesh& m = seq.frames[f];
    s.vertices += m.vertex_count();
    s.triangles += m.triangle_count();
    s.min_vertices = std::min<uint64_t>(s.min_vertices, m.vertex_count());
    s.max_vertices = std::max<uint64_t>(s.max_vertices, m.vertex_count());
    const match::ManifoldReport r = match::check_manifold(m.triangles, m.vertex_count());
    s.min_components = std::min(s.min_components, r.components);
    s.max_components = std::max(s.max_components, r.components);
    s.closed_manifold_frames += r.is_closed_manifold();
    if (f > 0 && m.triangles != seq.frames[f - 1].triangles) ++s.connectivity_changes;
  }
  return s;
}

struct CodecRun {
  uint64_t bytes = 0;
  double encode_seconds = 0, decode_seconds = 0;
  SequenceError error;
  std::optional<double> grid_hausdorff;  // with --grid: max over frames, relative
  uint32_t grid_intervals = 0;
};

// The largest grid Hausdorff distance of the decoded frames (match::grid_hausdorff()),
// relative to each original frame's diagonal.
StatusOr<double> measure_grid_hausdorff(const Sequence& seq, const std::vector<Mesh>& decoded,
                                        uint32_t intervals) {
  double largest = 0;
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    MC_ASSIGN_OR_RETURN(double d, match::grid_hausdorff(to_surface(seq.frames[f]),
                                                        to_surface(decoded[f]), intervals));
    largest = std::max(largest, d / seq.diagonals[f]);
  }
  return largest;
}

StatusOr<CodecRun> run_codec(const Sequence& seq, const Options& opt) {
  CodecRun run;
  EncoderOptions eo;
  eo.keyframe.quantization_bits = opt.qp;
  eo.keyframe.compression_level = opt.cl;
  eo.intra = opt.intra;
  eo.gop = opt.gop;
  PredictorOptions po;
  po.max_error = opt.max_error;
  po.residual_slack = opt.residual_slack;
  po.coded_strip = opt.strip;
  MC_RETURN_IF_ERROR(set_patch_sources(opt.patches, po));
  po.deformed_reuse = opt.deformed;
  MatcherPredictor predictor(po);
  if (!opt.intra) eo.predictor = &predictor;
  fmt::MemorySink sink;
  auto start = std::chrono::steady_clock::now();
  {
    MC_ASSIGN_OR_RETURN(Encoder encoder, Encoder::create(&sink, eo));
    for (const Mesh& m : seq.frames) MC_RETURN_IF_ERROR(encoder.add_frame(m));
    MC_RETURN_IF_ERROR(encoder.finish());
  }
  run.encode_seconds = seconds_since(start);
  run.bytes = sink.size();
  const std::vector<uint8_t> stream = sink.take();
  std::vector<Mesh> decoded;
  run.decode_seconds = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < opt.timing_repeats; ++rep) {
    auto source = std::make_unique<fmt::MemorySource>(stream);  // the copy is not timed
    start = std::chrono::steady_clock::now();
    MC_ASSIGN_OR_RETURN(Decoder decoder, Decoder::open(std::move(source)));
    if (decoder.frame_count() != seq.frames.size())
      return internal_error("decoder reports " + std::to_string(decoder.frame_count()) +
                            " frames, encoded " + std::to_string(seq.frames.size()));
    std::vector<Mesh> frames;
    for (uint32_t f = 0; f < decoder.frame_count(); ++f) {
      MC_ASSIGN_OR_RETURN(Mesh m, decoder.decode_frame(f));
      frames.push_back(std::move(m));
    }
    run.decode_seconds = std::min(run.decode_seconds, seconds_since(start));
    decoded = std::move(frames);
  }
  MC_ASSIGN_OR_RETURN(run.error, measure_error(seq, decoded, opt.samples));
  if (opt.grid > 0) {
    MC_ASSIGN_OR_RETURN(run.grid_hausdorff, measure_grid_hausdorff(seq, decoded, opt.grid));
    run.grid_intervals = opt.grid;
  }
  return run;
}

// Per-frame Draco at one qp: total bytes, in-process encode and decode time, error.
struct DracoPoint {
  int qp = 0;
  uint64_t bytes = 0;
  double encode_seconds = 0, decode_seconds = 0;
  SequenceError error;
};

StatusOr<DracoPoint> run_draco(const Sequence& seq, int qp, const Options& opt) {
  DracoPoint p;
  p.qp = qp;
  KeyframeSettings ks;
  ks.quantization_bits = qp;
  ks.compression_level = opt.cl;
  std::vector<std::vector<uint8_t>> payloads;
  auto start = std::chrono::steady_clock::now();
  for (const Mesh& m : seq.frames) {
    MC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, encode_keyframe(m, ks));
    p.bytes += bytes.size();
    payloads.push_back(std::move(bytes));
  }
  p.encode_seconds = seconds_since(start);
  std::vector<Mesh> decoded;
  p.decode_seconds = std::numeric_limits<double>::infinity();
  for (int rep = 0; rep < opt.timing_repeats; ++rep) {
    start = std::chrono::steady_clock::now();
    std::vector<Mesh> frames;
    for (const std::vector<uint8_t>& bytes : payloads) {
      MC_ASSIGN_OR_RETURN(Mesh m, decode_keyframe(bytes));
      frames.push_back(std::move(m));
    }
    p.decode_seconds = std::min(p.decode_seconds, seconds_since(start));
    decoded = std::move(frames);
  }
  MC_ASSIGN_OR_RETURN(p.error, measure_error(seq, decoded, opt.samples));
  return p;
}

EqualError equal_error(const std::vector<DracoPoint>& curve, double rms) {
  std::vector<bench::RatePoint> points;
  for (const DracoPoint& p : curve) points.push_back({p.qp, double(p.bytes), p.error.rms});
  return bench::equal_error(points, rms);
}

struct Result {
  std::string name;
  InputStats input;
  CodecRun codec;
  DracoPoint draco;  // at the codec's qp
  std::vector<DracoPoint> curve;
  EqualError equal;
};

StatusOr<Result> bench_sequence(const std::string& spec, const Options& opt) {
  MC_ASSIGN_OR_RETURN(Sequence seq, load_sequence(spec, opt.samples));
  Result r;
  r.name = seq.name;
  r.input = input_stats(seq);
  MC_ASSIGN_OR_RETURN(r.codec, run_codec(seq, opt));
  for (int qp = opt.ref_qp_min; qp <= opt.ref_qp_max; ++qp) {
    MC_ASSIGN_OR_RETURN(DracoPoint p, run_draco(seq, qp, opt));
    r.curve.push_back(p);
  }
  bool found = false;
  for (const DracoPoint& p : r.curve)
    if (p.qp == opt.qp) {
      r.draco = p;
      found = true;
    }
  if (!found) {
    MC_ASSIGN_OR_RETURN(r.draco, run_draco(seq, opt.qp, opt));
  }
  r.equal = equal_error(r.curve, r.codec.error.rms);
  return r;
}

std::string fmt_double(const char* format, double v) {
  if (std::isinf(v)) return "inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

void print_table(const Result& r, const Options& opt) {
  const double n = double(r.input.vertices);
  const uint32_t frame_count = r.input.frames;
  std::printf("\n### %s\n\n", r.name.c_str());
  std::printf("| quantity | value |\n|---|---|\n");
  std::printf("| frames | %u (connectivity changes in %u of %u pairs; components %u-%u) |\n",
              frame_count, r.input.connectivity_changes, frame_count > 0 ? frame_count - 1 : 0,
              r.input.min_components, r.input.max_components);
  std::printf("| vertices per frame | %llu-%llu (mean %.0f) |\n",
              (unsigned long long)r.input.min_vertices, (unsigned long long)r.input.max_vertices,
              n / double(frame_count));
  std::printf("| .mcs bytes (qp %d, cl %d) | %llu |\n", opt.qp, opt.cl,
              (unsigned long long)r.codec.bytes);
  std::printf("| per-frame Draco bytes (qp %d) | %llu |\n", opt.qp,
              (unsigned long long)r.draco.bytes);
  std::printf("| ratio (Draco / .mcs) | %.3f |\n", double(r.draco.bytes) / double(r.codec.bytes));
  std::printf("| bits per vertex (.mcs / Draco) | %.2f / %.2f |\n", 8.0 * double(r.codec.bytes) / n,
              8.0 * double(r.draco.bytes) / n);
  std::printf("| Hausdorff / diagonal (.mcs / Draco) | %.3e / %.3e |\n",
              r.codec.error.hausdorff, r.draco.error.hausdorff);
  if (r.codec.grid_hausdorff)
    std::printf("| Hausdorff / diagonal on a grid of %u intervals (.mcs) | %.3e |\n",
                r.codec.grid_intervals, *r.codec.grid_hausdorff);
  std::printf("| RMS / diagonal (.mcs / Draco) | %.3e / %.3e |\n", r.codec.error.rms,
              r.draco.error.rms);
  std::printf("| D1 PSNR dB (.mcs / Draco) | %s / %s |\n",
              fmt_double("%.2f", r.codec.error.d1_psnr).c_str(),
              fmt_double("%.2f", r.draco.error.d1_psnr).c_str());
  std::printf("| D2 PSNR dB (.mcs / Draco) | %s / %s |\n",
              fmt_double("%.2f", r.codec.error.d2_psnr).c_str(),
              fmt_double("%.2f", r.draco.error.d2_psnr).c_str());
  std::printf("| encode s (.mcs / Draco) | %.3f / %.3f |\n", r.codec.encode_seconds,
              r.draco.encode_seconds);
  std::printf("| decode s (.mcs / Draco) | %.3f / %.3f |\n", r.codec.decode_seconds,
              r.draco.decode_seconds);
  std::printf("| decode-time ratio (.mcs / Draco) | %.2f |\n",
              r.codec.decode_seconds / r.draco.decode_seconds);
  if (r.equal.bytes) {
    std::printf("| Draco bytes at equal RMS (qp %.2f) | %.0f |\n", r.equal.qp, *r.equal.bytes);
    std::printf("| ratio at equal RMS | %.3f |\n", *r.equal.bytes / double(r.codec.bytes));
  } else {
    std::printf("| ratio at equal RMS | n/a (RMS outside Draco qp %d-%d) |\n", opt.ref_qp_min,
                opt.ref_qp_max);
  }
}

// The corpus table of corpus/README.md: one row per sequence.
void print_summary(const std::vector<Result>& results, const Options& opt) {
  std::printf("\n### Summary\n\n| sequence | frames | vertices per frame | connectivity changes |"
              " components | closed manifold frames | per-frame Draco bytes (qp %d) |"
              " .mcs bytes | ratio | ratio at equal RMS |\n|---|---|---|---|---|---|---|---|---|---|\n",
              opt.qp);
  for (const Result& r : results) {
    const std::string equal =
        r.equal.bytes ? fmt_double("%.3f", *r.equal.bytes / double(r.codec.bytes)) : "n/a";
    std::printf("| %s | %u | %llu-%llu | %u of %u | %u-%u | %u | %llu | %llu | %.3f | %s |\n",
                r.name.c_str(), r.input.frames, (unsigned long long)r.input.min_vertices,
                (unsigned long long)r.input.max_vertices, r.input.connectivity_changes,
                r.input.frames > 0 ? r.input.frames - 1 : 0, r.input.min_components,
                r.input.max_components, r.input.closed_manifold_frames,
                (unsigned long long)r.draco.bytes, (unsigned long long)r.codec.bytes,
                double(r.draco.bytes) / double(r.codec.bytes), equal.c_str());
  }
}

nlohmann::ordered_json error_json(const SequenceError& e) {
  auto num = [](double v) {
    return std::isinf(v) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(v);
  };
  return {{"hausdorff_rel", e.hausdorff},
          {"rms_rel", e.rms},
          {"d1_psnr_db", num(e.d1_psnr)},
          {"d2_psnr_db", num(e.d2_psnr)}};
}

nlohmann::ordered_json result_json(const Result& r) {
  nlohmann::ordered_json j;
  j["name"] = r.name;
  j["frames"] = r.input.frames;
  j["vertices_total"] = r.input.vertices;
  j["triangles_total"] = r.input.triangles;
  j["vertices_min"] = r.input.min_vertices;
  j["vertices_max"] = r.input.max_vertices;
  j["components_min"] = r.input.min_components;
  j["components_max"] = r.input.max_components;
  j["connectivity_changes"] = r.input.connectivity_changes;
  j["closed_manifold_frames"] = r.input.closed_manifold_frames;
  j["mcs"] = {{"bytes", r.codec.bytes},
              {"bits_per_vertex", 8.0 * double(r.codec.bytes) / double(r.input.vertices)},
              {"encode_seconds", r.codec.encode_seconds},
              {"decode_seconds", r.codec.decode_seconds},
              {"error", error_json(r.codec.error)}};
  if (r.codec.grid_hausdorff) {
    j["mcs"]["error"]["grid_intervals"] = r.codec.grid_intervals;
    j["mcs"]["error"]["grid_hausdorff_rel"] = *r.codec.grid_hausdorff;
  }
  auto point = [](const DracoPoint& p) {
    return nlohmann::ordered_json{{"qp", p.qp},
                                  {"bytes", p.bytes},
                                  {"encode_seconds", p.encode_seconds},
                                  {"decode_seconds", p.decode_seconds},
                                  {"error", error_json(p.error)}};
  };
  j["draco"] = point(r.draco);
  j["ratio"] = double(r.draco.bytes) / double(r.codec.bytes);
  j["decode_time_ratio"] = r.codec.decode_seconds / r.draco.decode_seconds;
  nlohmann::ordered_json curve = nlohmann::ordered_json::array();
  for (const DracoPoint& p : r.curve) curve.push_back(point(p));
  j["draco_curve"] = curve;
  if (r.equal.bytes) {
    j["equal_rms"] = {{"draco_bytes", *r.equal.bytes},
                      {"draco_qp", r.equal.qp},
                      {"ratio", *r.equal.bytes / double(r.codec.bytes)}};
  } else {
    j["equal_rms"] = nullptr;
  }
  return j;
}

int run(const Options& opt) {
  nlohmann::ordered_json all;
  all["qp"] = opt.qp;
  all["cl"] = opt.cl;
  all["samples"] = opt.samples;
  all["timing_repeats"] = opt.timing_repeats;
  all["patches"] = opt.patches;
  all["deformed"] = opt.deformed;
  all["sequences"] = nlohmann::ordered_json::array();
  int exit_code = 0;
  std::vector<Result> results;
  for (const std::string& spec : opt.sequences) {
    StatusOr<Result> r = bench_sequence(spec, opt);
    if (!r.ok()) {
      std::fprintf(stderr, "mcbench: %s: %s\n", spec.c_str(), r.status().to_string().c_str());
      exit_code = tool_exit_code(r.status().code());
      continue;
    }
    print_table(*r, opt);
    std::fflush(stdout);
    all["sequences"].push_back(result_json(*r));
    results.push_back(std::move(r).value());
  }
  print_summary(results, opt);
  if (!opt.json_path.empty()) {
    std::ofstream out(opt.json_path);
    out << all.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "mcbench: cannot write %s\n", opt.json_path.c_str());
      return 2;
    }
  }
  return exit_code;
}

}  // namespace
}  // namespace mc

int main(int argc, char** argv) {
  CLI::App app{"mcbench: the codec against per-frame Draco, with errors and times"};
  mc::Options opt;
  app.add_option("sequences", opt.sequences, "[name=]directory, glob or printf pattern")
      ->required();
  app.add_option("--qp", opt.qp, "codec and reference quantization bits")->check(CLI::Range(1, 30));
  app.add_option("--cl", opt.cl, "Draco compression level")->check(CLI::Range(0, 10));
  app.add_option("--ref-qp-min", opt.ref_qp_min, "lowest qp of the Draco curve")
      ->check(CLI::Range(1, 30));
  app.add_option("--ref-qp-max", opt.ref_qp_max, "highest qp of the Draco curve")
      ->check(CLI::Range(1, 30));
  app.add_option("--samples", opt.samples, "area-weighted samples per frame for the errors")
      ->check(CLI::Range(0u, 1000000u));
  app.add_option("--grid", opt.grid,
                 "also the codec's Hausdorff distance on a grid of this many intervals per side "
                 "on every triangle, both ways (0: off; 32 takes about a second a 3k-vertex frame)")
      ->check(CLI::Range(0u, mc::match::kMaxGridIntervals));
  app.add_option("--timing-repeats", opt.timing_repeats, "decode runs; the fastest is reported")
      ->check(CLI::Range(1, 100));
  app.add_option("--json", opt.json_path, "also write the results as JSON");
  app.add_flag("--intra", opt.intra, "keyframes only (format 1.0)");
  app.add_option("--gop", opt.gop, "longest keyframe interval");
  app.add_option("--residual-slack", opt.residual_slack,
                 "steps a residual may be off its fitted value to cost fewer bits (0.5: rounding)")
      ->check(CLI::Range(0.5, 8.0));
  app.add_option("--max-error", opt.max_error,
                 "largest Hausdorff distance of a predicted frame, relative to the diagonal");
  app.add_flag("!--no-strip", opt.strip,
               "keep the seam strip in the Draco remainder (no format 1.5 strip)");
  app.add_option("--patches", opt.patches,
                 "patch sources, as mcenc's: auto (the full pipeline), components (the "
                 "small-motion fast path alone) or matcher")
      ->check(CLI::IsMember({"auto", "components", "matcher"}))
      ->capture_default_str();
  app.add_flag("--deformed,!--no-deformed", opt.deformed,
               "as mcenc's: also plan deforming components from their non-rigid fit (default)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 1;
  }
  if (opt.ref_qp_min > opt.ref_qp_max) {
    std::fprintf(stderr, "mcbench: --ref-qp-min exceeds --ref-qp-max\n");
    return 1;
  }
  return mc::run(opt);
}
