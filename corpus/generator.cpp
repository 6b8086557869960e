// The corpus generator (see generator.h): frame fields, extraction, and byte-exact writers.
#include "corpus/generator.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "corpus/extract.h"
#include "format/file_io.h"

namespace mc::corpus {
namespace {

constexpr int kSignificantDigits = 6;

// Appends `v` with 6 significant digits in the shortest general notation ("0.5", "-1.25e-05").
void append_float(std::string& out, float v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general,
                               kSignificantDigits);
  out.append(buf, r.ptr);
}

float round_to_text(float v) {
  std::string s;
  append_float(s, v);
  float back = 0;
  std::from_chars(s.data(), s.data() + s.size(), back);
  return back == 0.0f ? 0.0f : back;  // no negative zero
}

void append_u32(std::string& out, uint32_t v) {
  char buf[16];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

template <typename T>
void append_le(std::vector<uint8_t>& out, T v) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

Status write_text(const std::string& path, const std::string& text) {
  return fmt::write_file_atomic(
      path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

std::string sequence_json(const GeneratorOptions& o) {
  nlohmann::ordered_json j;
  j["generator"] = "mccorpus";
  j["kind"] = std::string(kind_name(o.kind));
  j["seed"] = o.seed;
  j["resolution"] = o.resolution;
  j["frames"] = o.frames;
  j["frame_seconds"] = 1.0 / 30.0;
  j["files"] = frame_file_name(0, o.format);
  return j.dump(2) + "\n";
}

}  // namespace

StatusOr<GeneratedFrame> generate_frame(const GeneratorOptions& options, uint32_t frame) {
  const FrameField f = frame_field(options.kind, options.seed, frame);
  ExtractOptions extract;
  extract.resolution = options.resolution;
  extract.jitter = f.grid_jitter;
  MC_ASSIGN_OR_RETURN(Mesh mesh, extract_surface(f.field, extract));
  for (Vec3f& p : mesh.positions)
    for (float& c : p) c = round_to_text(c);
  return GeneratedFrame{std::move(mesh), f.transform};
}

std::string frame_file_name(uint32_t frame, FileFormat format) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%04u.%s", frame, format == FileFormat::kObj ? "obj" : "ply");
  return buf;
}

std::string obj_text(const Mesh& mesh) {
  std::string out;
  out.reserve(mesh.vertex_count() * 32 + mesh.triangle_count() * 20);
  for (const Vec3f& p : mesh.positions) {
    out += 'v';
    for (float c : p) {
      out += ' ';
      append_float(out, c);
    }
    out += '\n';
  }
  for (const Triangle& t : mesh.triangles) {
    out += 'f';
    for (uint32_t i : t) {
      out += ' ';
      append_u32(out, i + 1);
    }
    out += '\n';
  }
  return out;
}

std::vector<uint8_t> ply_bytes(const Mesh& mesh) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment mccorpus\nelement vertex ";
  append_u32(header, uint32_t(mesh.vertex_count()));
  header += "\nproperty float x\nproperty float y\nproperty float z\nelement face ";
  append_u32(header, uint32_t(mesh.triangle_count()));
  header += "\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + mesh.vertex_count() * 12 + mesh.triangle_count() * 13);
  for (const Vec3f& p : mesh.positions)
    for (float c : p) append_le(out, c);
  for (const Triangle& t : mesh.triangles) {
    out.push_back(3);
    for (uint32_t i : t) append_le(out, int32_t(i));
  }
  return out;
}

std::string transforms_json(const std::vector<RigidTransform>& transforms) {
  nlohmann::ordered_json j;
  j["convention"] = "p_frame = rotation * p_ref + translation; rotation is 3x3 row-major";
  j["reference_frame"] = 0;
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (size_t f = 0; f < transforms.size(); ++f) {
    nlohmann::ordered_json e;
    e["frame"] = f;
    std::vector<double> r;
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) r.push_back(transforms[f].rotation(row, col));
    e["rotation"] = r;
    e["translation"] = {transforms[f].translation.x(), transforms[f].translation.y(),
                        transforms[f].translation.z()};
    frames.push_back(e);
  }
  j["frames"] = frames;
  return j.dump(2) + "\n";
}

Status write_sequence(const GeneratorOptions& options, const std::string& out_dir) {
  if (options.frames == 0 || options.frames > kMaxFrames)
    return invalid_argument("frames must be in [1, " + std::to_string(kMaxFrames) + "]");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return io_error(out_dir + ": cannot create directory: " + ec.message());
  std::vector<RigidTransform> transforms;
  for (uint32_t f = 0; f < options.frames; ++f) {
    MC_ASSIGN_OR_RETURN(GeneratedFrame frame, generate_frame(options, f));
    const std::string path = out_dir + "/" + frame_file_name(f, options.format);
    if (options.format == FileFormat::kObj) {
      MC_RETURN_IF_ERROR(write_text(path, obj_text(frame.mesh)));
    } else {
      MC_RETURN_IF_ERROR(fmt::write_file_atomic(path, ply_bytes(frame.mesh)));
    }
    if (frame.transform) transforms.push_back(*frame.transform);
  }
  if (kind_has_transforms(options.kind))
    MC_RETURN_IF_ERROR(write_text(out_dir + "/transforms.json", transforms_json(transforms)));
  return write_text(out_dir + "/sequence.json", sequence_json(options));
}

}  // namespace mc::corpus
