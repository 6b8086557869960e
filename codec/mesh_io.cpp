// read_mesh (format by extension, then by magic bytes) and the helpers the mesh readers and
// writers share (mesh_io_internal.h): capped warnings, messages naming file and line, float
// parsing and shortest float formatting.
#include "codec/mesh_io.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>

#include "codec/mesh_io_internal.h"
#include "format/file_io.h"

namespace mc {
namespace io {

void add_warning(ReadReport* report, std::string warning) {
  if (!report) return;
  if (report->warnings.size() < kMaxWarnings) {
    report->warnings.push_back(std::move(warning));
  } else if (report->warnings.size() == kMaxWarnings) {
    report->warnings.push_back("further warnings suppressed");
  }
}

Status bad_input_at_line(std::string_view name, uint64_t line, std::string_view what) {
  return bad_input(std::string(name) + ":" + std::to_string(line) + ": " + std::string(what));
}

Status bad_input_in(std::string_view name, std::string_view what) {
  return bad_input(std::string(name) + ": " + std::string(what));
}

FloatParse parse_float(const char*& p, const char* end, float* out) {
  const char* q = p;
  if (q < end && *q == '+') ++q;
  if (q < end && *q == '+') return FloatParse::kMalformed;  // "++1"
  float f = 0;
  auto [next, ec] = std::from_chars(q, end, f);
  if (ec == std::errc::result_out_of_range) {
    // from_chars reports underflow and overflow alike; keep underflow as 0 or subnormal.
    double d = 0;
    auto r = std::from_chars(q, end, d);
    if (r.ec == std::errc::invalid_argument) return FloatParse::kMalformed;
    if (r.ec != std::errc() || !(std::fabs(d) < double(std::numeric_limits<float>::max()))) {
      return FloatParse::kNonFinite;
    }
    f = float(d);
    next = r.ptr;
  } else if (ec != std::errc()) {
    return FloatParse::kMalformed;
  }
  if (next < end && !(*next == ' ' || *next == '\t' || *next == '\r' || *next == '\n' ||
                      *next == '#' || *next == '\f' || *next == '\v')) {
    return FloatParse::kMalformed;  // "1.5abc", "1,5"
  }
  if (!std::isfinite(f)) return FloatParse::kNonFinite;
  *out = f;
  p = next;
  return FloatParse::kOk;
}

char* format_float(char* buf, float value) {
  if (value == 0.0f) value = 0.0f;  // writes "-0" as "0"
  return std::to_chars(buf, buf + 32, value).ptr;
}

std::string to_lower_ascii(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  }
  return out;
}

Status check_mesh_for_writing(std::string_view path, const Mesh& mesh) {
  for (const Vec3f& p : mesh.positions) {
    if (!is_finite(p)) return invalid_argument(std::string(path) + ": non-finite vertex position");
  }
  for (const Triangle& t : mesh.triangles) {
    for (uint32_t i : t) {
      if (i >= mesh.positions.size()) {
        return invalid_argument(std::string(path) + ": triangle index " + std::to_string(i) +
                                " out of range (" + std::to_string(mesh.positions.size()) +
                                " vertices)");
      }
    }
  }
  return Status::ok_status();
}

}  // namespace io

namespace {

enum class MeshFormat { kUnknown, kObj, kPly, kStl, kGltf, kGlb };

MeshFormat format_from_extension(const std::string& path) {
  const std::string ext = io::to_lower_ascii(std::filesystem::path(path).extension().string());
  if (ext == ".obj") return MeshFormat::kObj;
  if (ext == ".ply") return MeshFormat::kPly;
  if (ext == ".stl") return MeshFormat::kStl;
  if (ext == ".gltf") return MeshFormat::kGltf;
  if (ext == ".glb") return MeshFormat::kGlb;
  return MeshFormat::kUnknown;
}

bool starts_with(std::span<const uint8_t> bytes, std::string_view prefix) {
  return bytes.size() >= prefix.size() &&
         std::equal(prefix.begin(), prefix.end(), bytes.begin(),
                    [](char a, uint8_t b) { return uint8_t(a) == b; });
}

// Guesses the format of a file with an unknown extension from its first bytes.
MeshFormat format_from_magic(std::span<const uint8_t> bytes) {
  if (starts_with(bytes, "glTF")) return MeshFormat::kGlb;
  if (starts_with(bytes, "ply\n") || starts_with(bytes, "ply\r\n")) return MeshFormat::kPly;
  if (bytes.size() >= 84) {
    const uint32_t n = uint32_t(bytes[80]) | uint32_t(bytes[81]) << 8 |
                       uint32_t(bytes[82]) << 16 | uint32_t(bytes[83]) << 24;
    if (uint64_t(n) * 50 + 84 == bytes.size()) return MeshFormat::kStl;
  }
  if (starts_with(bytes, "solid")) return MeshFormat::kStl;
  size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' ||
                              bytes[i] == '\n')) {
    ++i;
  }
  if (i < bytes.size() && bytes[i] == '{') return MeshFormat::kGltf;
  const size_t probe = std::min<size_t>(bytes.size(), 4096);
  for (size_t j = 0; j < probe; ++j) {
    if (bytes[j] == 0) return MeshFormat::kUnknown;  // binary, and none of the above
  }
  return bytes.empty() ? MeshFormat::kUnknown : MeshFormat::kObj;
}

}  // namespace

StatusOr<Mesh> read_mesh(const std::string& path, ReadReport* report) {
  MC_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, fmt::read_file(path));
  MeshFormat format = format_from_extension(path);
  if (format == MeshFormat::kUnknown) format = format_from_magic(bytes);
  switch (format) {
    case MeshFormat::kObj:
      return read_obj_text(
          std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path,
          report);
    case MeshFormat::kPly: return read_ply_bytes(bytes, path, report);
    case MeshFormat::kStl: return read_stl_bytes(bytes, path, report);
    case MeshFormat::kGltf: return read_gltf_bytes(bytes, path, false, report);
    case MeshFormat::kGlb: return read_gltf_bytes(bytes, path, true, report);
    case MeshFormat::kUnknown: break;
  }
  return bad_input(path + ": unknown mesh format (expected .obj, .ply, .stl, .gltf or .glb)");
}

}  // namespace mc
