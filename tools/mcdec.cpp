// mcdec: decodes a .mcs stream into one mesh file per frame (README.md, "mcdec").
//
// Frames are written into a temporary folder inside OUTDIR and moved into place only when
// every requested frame decoded, so a failed run leaves no partial output.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "codec/decoder.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

namespace fs = std::filesystem;
constexpr const char* kTool = "mcdec";

struct Options {
  std::string input;
  std::string output_dir;
  std::string format = "obj";
  std::string frames;  // "A:B", inclusive; either side may be empty
  bool draco = false;
  bool ids = false;         // persistent vertex ids (PLY "id", glTF "_ID")
  bool velocities = false;  // per-vertex velocities (PLY "vx vy vz", glTF "_VELOCITY")
  bool quiet = false;
};

// Velocities of a frame's vertices: (p - p_source) x frame rate, in units per second when the
// stream knows its frame rate and per frame otherwise; for a vertex that splits reused
// triangles (format 1.8) the mean of the corners it lies between (it moves with the surface
// there); zero for other vertices without a source (every vertex of a keyframe, the remainder
// of a predicted frame).
std::vector<std::array<float, 3>> velocities(const DecodedFrame& frame,
                                             const DecodedFrame* previous, double rate) {
  std::vector<std::array<float, 3>> v(frame.mesh.vertex_count(), {0.f, 0.f, 0.f});
  if (!previous) return v;
  for (size_t i = 0; i < v.size(); ++i) {
    const uint32_t s = frame.source_vertex[i];
    if (s == DecodedFrame::kNoSource || s >= previous->mesh.vertex_count()) continue;
    for (int a = 0; a < 3; ++a)
      v[i][size_t(a)] = float((double(frame.mesh.positions[i][size_t(a)]) -
                               double(previous->mesh.positions[s][size_t(a)])) * rate);
  }
  // In order: a split's corners are reused vertices or earlier splits'.
  for (size_t k = 0; k < frame.split_corners.size(); ++k) {
    const size_t i = size_t(frame.first_split) + k;
    if (i >= v.size()) break;
    std::array<double, 3> sum{};
    int n = 0;
    for (uint32_t c : frame.split_corners[k]) {
      if (c >= i) continue;  // kNoSource, or not before it
      for (size_t a = 0; a < 3; ++a) sum[a] += double(v[c][a]);
      ++n;
    }
    if (n > 0)
      for (size_t a = 0; a < 3; ++a) v[i][a] = float(sum[a] / n);
  }
  return v;
}

struct FrameRange {
  uint32_t first = 0, last = 0;
};

StatusOr<FrameRange> parse_range(const std::string& text, uint32_t frame_count) {
  if (frame_count == 0) return invalid_argument("the stream has no frames");
  FrameRange r{0, frame_count - 1};
  if (text.empty()) return r;
  const size_t colon = text.find(':');
  auto parse = [&](const std::string& s, uint32_t* out) -> Status {
    if (s.empty()) return Status();
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
    if (*end != '\0' || s[0] == '-') return invalid_argument("--frames: bad number '" + s + "'");
    if (v >= frame_count)
      return invalid_argument("--frames: frame " + s + " is past the last frame (" +
                              std::to_string(frame_count - 1) + ")");
    *out = uint32_t(v);
    return Status();
  };
  if (colon == std::string::npos) {
    MC_RETURN_IF_ERROR(parse(text, &r.first));
    r.last = r.first;
  } else {
    MC_RETURN_IF_ERROR(parse(text.substr(0, colon), &r.first));
    MC_RETURN_IF_ERROR(parse(text.substr(colon + 1), &r.last));
  }
  if (r.first > r.last) return invalid_argument("--frames: empty range '" + text + "'");
  return r;
}

std::string frame_name(uint32_t index, uint32_t frame_count, const std::string& ext) {
  const int digits = std::max(4, int(std::to_string(frame_count - 1).size()));
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "frame_%0*u.%s", digits, index, ext.c_str());
  return buffer;
}

// The previous frame's state, when velocities need it.
struct Previous {
  std::optional<uint32_t> index;
  DecodedFrame state;
};

Status write_frame(Decoder& decoder, uint32_t index, const Options& o, const fs::path& path,
                   Previous& previous) {
  const bool predicted = decoder.frames()[index].type == fmt::FrameType::kPredicted;
  if (o.velocities && predicted && previous.index != index - 1) {
    MC_ASSIGN_OR_RETURN(previous.state, decoder.decode_frame_state(index - 1));
    previous.index = index - 1;
  }
  MC_ASSIGN_OR_RETURN(DecodedFrame state, decoder.decode_frame_state(index));
  const Mesh& mesh = state.mesh;
  VertexExtras extras;
  if (o.ids) extras.ids = state.vertex_ids;
  if (o.velocities) {
    const auto& h = decoder.header();
    const double rate = h.frame_rate_num ? double(h.frame_rate_num) / h.frame_rate_den : 1.0;
    extras.velocities = velocities(state, predicted ? &previous.state : nullptr, rate);
  }
  if (o.velocities) {
    previous.index = index;
    previous.state = std::move(state);
  }
  const Mesh& out = o.velocities ? previous.state.mesh : mesh;
  const VertexExtras* ex = (o.ids || o.velocities) ? &extras : nullptr;
  if (o.format == "obj") return write_obj(path.string(), out);
  if (o.format == "ply") return write_ply(path.string(), out, ex);
  if (o.draco && !out.empty() && !predicted) {
    MC_ASSIGN_OR_RETURN(std::vector<uint8_t> payload, decoder.frame_payload(index));
    return write_glb_draco(path.string(), payload, uint32_t(out.vertex_count()),
                           uint32_t(out.triangle_count()), bounding_box(out));
  }
  if (o.draco && !out.empty()) {
    // Draco-coded at the stream's qp and cl (one more rounding, to that grid over the frame's
    // own box); a stream stored without quantization (qp 0) is coded at 30 bits.
    const int qp = decoder.header().quantization_bits;
    const KeyframeSettings settings{qp ? qp : 30, decoder.header().compression_level};
    MC_ASSIGN_OR_RETURN(const std::vector<uint8_t> payload, encode_keyframe(out, settings));
    MC_ASSIGN_OR_RETURN(const Mesh coded, decode_keyframe(payload));  // its exact box
    return write_glb_draco(path.string(), payload, uint32_t(coded.vertex_count()),
                           uint32_t(coded.triangle_count()), bounding_box(coded));
  }
  return write_glb(path.string(), out, ex);
}

// Moves every file of `staging` into `dir`, then removes `staging`.
Status publish(const fs::path& staging, const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(staging, ec)) {
    fs::rename(entry.path(), dir / entry.path().filename(), ec);
    if (ec) return io_error((dir / entry.path().filename()).string() + ": " + ec.message());
  }
  fs::remove_all(staging, ec);
  return Status();
}

Status run(const Options& o) {
  if (o.format != "obj" && o.format != "ply" && o.format != "glb")
    return invalid_argument("--format must be obj, ply or glb, got '" + o.format + "'");
  if (o.draco && o.format != "glb") return invalid_argument("--draco needs --format glb");
  if ((o.ids || o.velocities) && o.format == "obj")
    return invalid_argument("--ids and --velocities need --format ply or glb");
  if ((o.ids || o.velocities) && o.draco)
    return invalid_argument("--ids and --velocities cannot be combined with --draco");
  MC_ASSIGN_OR_RETURN(Decoder decoder, Decoder::open_file(o.input));
  MC_ASSIGN_OR_RETURN(FrameRange range, parse_range(o.frames, decoder.frame_count()));

  std::error_code ec;
  fs::create_directories(o.output_dir, ec);
  if (ec) return io_error(o.output_dir + ": cannot create: " + ec.message());
  const fs::path staging = fs::path(o.output_dir) / (".mcdec-" + std::to_string(::getpid()));
  fs::create_directories(staging, ec);
  if (ec) return io_error(staging.string() + ": cannot create: " + ec.message());
  // Ctrl-C removes the frames written so far and the staging folder (newest first).
  std::vector<fmt::RemoveOnSignal> staged;
  staged.emplace_back(staging.string());

  Previous previous;
  Progress progress(kTool, range.last - range.first + 1);
  for (uint32_t i = range.first; i <= range.last; ++i) {
    const fs::path path = staging / frame_name(i, decoder.frame_count(), o.format);
    Status s = write_frame(decoder, i, o, path, previous);
    if (!s.ok()) {
      fs::remove_all(staging, ec);
      return s.with_context(o.input);
    }
    staged.emplace_back(path.string());
    progress.update(i - range.first + 1);
  }
  MC_RETURN_IF_ERROR(publish(staging, o.output_dir));
  if (!o.quiet)
    std::printf("%s: wrote frames %u..%u to %s\n", kTool, range.first, range.last,
                o.output_dir.c_str());
  return Status();
}

}  // namespace
}  // namespace mc::tools

int main(int argc, char** argv) {
  using namespace mc::tools;
  Options o;
  CLI::App app{"mcdec: decode a .mcs stream into one mesh file per frame"};
  app.add_option("input", o.input, "input .mcs file")->required();
  app.add_option("-o,--output", o.output_dir, "output folder")->required();
  app.add_option("--format", o.format, "obj, ply (binary) or glb")->capture_default_str();
  app.add_option("--frames", o.frames, "frames A:B (inclusive; A: or :B open), or one frame A");
  app.add_flag("--draco", o.draco,
               "with --format glb: keyframes as glTF KHR_draco_mesh_compression, payload copied");
  app.add_flag("--ids", o.ids,
               "persistent vertex ids: PLY property 'id', glTF attribute _ID (needs ply or glb)");
  app.add_flag("--velocities", o.velocities,
               "vertex velocities (units/s, or units/frame without --fps at encode): PLY "
               "'vx vy vz', glTF _VELOCITY");
  app.add_flag("-q,--quiet", o.quiet, "no summary line");
  return run_tool(kTool, app, argc, argv, [&] { return run(o); });
}
