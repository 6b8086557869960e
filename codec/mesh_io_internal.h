// Private helpers shared by the mesh readers and writers (obj_io.cpp, ply_io.cpp, stl_io.cpp,
// gltf_io.cpp, glb_writer.cpp): capped warnings, error messages that name the file, number
// parsing and formatting, little-endian byte packing. Not part of the public API.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"
#include "codec/mesh_io.h"

namespace mc::io {

// At most this many warnings are kept per read; the rest are counted in one last warning.
inline constexpr size_t kMaxWarnings = 32;

// Appends a warning to `report` (if any), keeping at most kMaxWarnings.
void add_warning(ReadReport* report, std::string warning);

// "name:line: what" as kBadInput.
Status bad_input_at_line(std::string_view name, uint64_t line, std::string_view what);
// "name: what" as kBadInput.
Status bad_input_in(std::string_view name, std::string_view what);

// Parses a float at [p, end) in the C locale (optional leading '+'), correctly rounded.
// Values below the float range become 0 or subnormal; values above it, NaN and Inf fail.
// On success advances `p` past the number and returns true.
enum class FloatParse { kOk, kMalformed, kNonFinite };
FloatParse parse_float(const char*& p, const char* end, float* out);

// Shortest decimal that reads back to exactly `value` ("0.1", "-3", "1e-07").
// Writes into `buf` (at least 32 bytes) and returns the end.
char* format_float(char* buf, float value);

// Appends `value` as little-endian bytes.
template <typename T>
void append_le(std::vector<uint8_t>& out, T value) {
  static_assert(std::is_trivially_copyable_v<T>);
  uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
  }
  out.insert(out.end(), bytes, bytes + sizeof(T));
}

// Whether all three coordinates are finite.
inline bool is_finite(const Vec3f& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// kInvalidArgument unless every triangle index is in range and every position finite: what a
// writer checks so that everything it writes reads back.
Status check_mesh_for_writing(std::string_view path, const Mesh& mesh);

// Lower-case copy of an ASCII string.
std::string to_lower_ascii(std::string_view s);

}  // namespace mc::io
