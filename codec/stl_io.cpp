// STL reader, binary and ascii. STL stores three corner positions per triangle and no shared
// vertices; corners with exactly equal positions (+0 and -0 alike) are welded into one vertex,
// in order of first appearance. A file is binary when its size is exactly 84 + 50 * (the
// triangle count at byte 80), whatever its first bytes say (many binary writers start the
// header with "solid"); otherwise a file starting with "solid" is ascii; anything else is a
// binary file whose count does not match its size, which is kBadInput.
#include <charconv>
#include <cstring>
#include <unordered_map>

#include "codec/mesh_io.h"
#include "codec/mesh_io_internal.h"

namespace mc {
namespace {

struct PositionKey {
  uint32_t bits[3];
  bool operator==(const PositionKey& o) const {
    return bits[0] == o.bits[0] && bits[1] == o.bits[1] && bits[2] == o.bits[2];
  }
};

struct PositionKeyHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.bits[0] * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) + k.bits[1] * 0xBF58476D1CE4E5B9ull;
    h ^= (h >> 31) + k.bits[2] * 0x94D049BB133111EBull;
    return size_t(h ^ (h >> 32));
  }
};

// Builds the welded mesh corner by corner.
class Welder {
 public:
  explicit Welder(size_t triangles) {
    map_.reserve(triangles / 2 + 1);  // closed meshes have about half as many vertices
    mesh_.triangles.reserve(triangles);
  }
  uint32_t add(Vec3f p) {
    PositionKey key;
    for (int a = 0; a < 3; ++a) {
      if (p[a] == 0.0f) p[a] = 0.0f;  // -0 welds with +0
      std::memcpy(&key.bits[a], &p[a], 4);
    }
    const auto [it, inserted] = map_.try_emplace(key, uint32_t(mesh_.positions.size()));
    if (inserted) mesh_.positions.push_back(p);
    return it->second;
  }
  void add_triangle(const Triangle& t) { mesh_.triangles.push_back(t); }
  Mesh take() { return std::move(mesh_); }

 private:
  std::unordered_map<PositionKey, uint32_t, PositionKeyHash> map_;
  Mesh mesh_;
};

uint32_t load_u32_le(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

float load_f32_le(const uint8_t* p) {
  const uint32_t bits = load_u32_le(p);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

StatusOr<Mesh> read_binary_stl(std::span<const uint8_t> bytes, std::string_view name) {
  const uint32_t n = load_u32_le(bytes.data() + 80);
  Welder welder(n);
  for (uint32_t t = 0; t < n; ++t) {
    const uint8_t* rec = bytes.data() + 84 + size_t(t) * 50 + 12;  // skip the normal
    Triangle tri;
    for (int c = 0; c < 3; ++c) {
      const Vec3f p{load_f32_le(rec + c * 12), load_f32_le(rec + c * 12 + 4),
                    load_f32_le(rec + c * 12 + 8)};
      if (!io::is_finite(p)) {
        return io::bad_input_in(name, "triangle " + std::to_string(t) + ": non-finite coordinate");
      }
      tri[c] = welder.add(p);
    }
    welder.add_triangle(tri);
  }
  return welder.take();
}

// Ascii STL: "solid", then per facet "facet normal n n n / outer loop / vertex x y z (x3) /
// endloop / endfacet", then "endsolid". Parsed as a token stream with line numbers.
class AsciiStlReader {
 public:
  AsciiStlReader(std::string_view text, std::string_view name) : text_(text), name_(name) {}
  StatusOr<Mesh> read();

 private:
  std::string_view next_token();
  Status expect(std::string_view word);
  Status read_vertex(Vec3f* p);
  Status read_facet(Welder& welder);
  Status error(std::string_view what) const { return io::bad_input_at_line(name_, line_, what); }

  std::string_view text_;
  std::string_view name_;
  size_t pos_ = 0;
  uint64_t line_ = 1;
};

std::string_view AsciiStlReader::next_token() {
  while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                 text_[pos_] == '\r' || text_[pos_] == '\n')) {
    if (text_[pos_] == '\n') ++line_;
    ++pos_;
  }
  const size_t start = pos_;
  while (pos_ < text_.size() && !(text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                  text_[pos_] == '\r' || text_[pos_] == '\n')) {
    ++pos_;
  }
  return text_.substr(start, pos_ - start);
}

Status AsciiStlReader::expect(std::string_view word) {
  const std::string_view t = next_token();
  if (t != word) {
    return error("expected '" + std::string(word) + "', found '" + std::string(t.substr(0, 32)) +
                 "'");
  }
  return Status::ok_status();
}

Status AsciiStlReader::read_vertex(Vec3f* p) {
  MC_RETURN_IF_ERROR(expect("vertex"));
  for (int a = 0; a < 3; ++a) {
    const std::string_view t = next_token();
    const char* b = t.data();
    const io::FloatParse r = io::parse_float(b, t.data() + t.size(), &(*p)[a]);
    if (r == io::FloatParse::kNonFinite) return error("non-finite vertex coordinate");
    if (r != io::FloatParse::kOk || b != t.data() + t.size() || t.empty()) {
      return error("malformed vertex coordinate");
    }
  }
  return Status::ok_status();
}

Status AsciiStlReader::read_facet(Welder& welder) {
  MC_RETURN_IF_ERROR(expect("normal"));
  for (int a = 0; a < 3; ++a) next_token();  // the normal is recomputable; not checked
  MC_RETURN_IF_ERROR(expect("outer"));
  MC_RETURN_IF_ERROR(expect("loop"));
  Triangle tri;
  for (int c = 0; c < 3; ++c) {
    Vec3f p;
    MC_RETURN_IF_ERROR(read_vertex(&p));
    tri[c] = welder.add(p);
  }
  MC_RETURN_IF_ERROR(expect("endloop"));
  MC_RETURN_IF_ERROR(expect("endfacet"));
  welder.add_triangle(tri);
  return Status::ok_status();
}

StatusOr<Mesh> AsciiStlReader::read() {
  MC_RETURN_IF_ERROR(expect("solid"));
  // The solid's name runs to the end of the line.
  while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  Welder welder(text_.size() / 256);  // an ascii facet takes about 250 bytes
  for (;;) {
    const std::string_view t = next_token();
    if (t == "facet") {
      MC_RETURN_IF_ERROR(read_facet(welder));
    } else if (t == "endsolid") {
      return welder.take();
    } else if (t.empty()) {
      return error("ascii STL ends without 'endsolid'");
    } else {
      return error("expected 'facet' or 'endsolid', found '" + std::string(t.substr(0, 32)) + "'");
    }
  }
}

Status size_mismatch(std::span<const uint8_t> bytes, std::string_view name) {
  if (bytes.size() < 84) return io::bad_input_in(name, "STL file shorter than its 84-byte header");
  return io::bad_input_in(name, "binary STL claims " +
                                    std::to_string(load_u32_le(bytes.data() + 80)) +
                                    " triangles but has " + std::to_string(bytes.size()) +
                                    " bytes (expected 84 + 50 per triangle)");
}

}  // namespace

StatusOr<Mesh> read_stl_bytes(std::span<const uint8_t> bytes, std::string_view name,
                              ReadReport* report) {
  try {
    StatusOr<Mesh> mesh = bad_input(std::string(name) + ": not an STL file");
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    if (bytes.size() >= 84 && 84 + 50 * uint64_t(load_u32_le(bytes.data() + 80)) == bytes.size()) {
      mesh = read_binary_stl(bytes, name);
    } else if (text.substr(0, 5) == "solid") {
      mesh = AsciiStlReader(text, name).read();
    } else {
      return size_mismatch(bytes, name);
    }
    // Facet normals are dropped (one per triangle); they are recomputable from positions.
    if (mesh.ok() && report) report->dropped_normals += mesh->triangle_count();
    return mesh;
  } catch (const std::bad_alloc&) {
    return limit_exceeded(std::string(name) + ": out of memory while reading STL");
  }
}

}  // namespace mc
