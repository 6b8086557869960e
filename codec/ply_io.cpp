// Stanford PLY reader (ascii, binary_little_endian, binary_big_endian) and binary
// little-endian writer. The reader takes x, y, z of `element vertex` in any numeric type and
// `list <uchar|ushort|uint|...> <int|uint|...> vertex_indices` (or `vertex_index`) of
// `element face`, fan-triangulates polygons, and skips every other element and property.
// Each element count in the header is checked against the bytes after the header before
// anything is allocated (an element needs at least one byte per property in ascii and the
// sum of its fixed-size parts in binary).
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "codec/mesh_io.h"
#include "codec/mesh_io_internal.h"
#include "format/file_io.h"

namespace mc {
namespace {

enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };
enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // the value type (the item type for a list)
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::vector<PlyElement> elements;
  size_t data_offset = 0;  // first byte after "end_header\n"
  uint64_t lines = 0;      // header lines, for ascii line numbers
};

bool parse_type(std::string_view s, PlyType* type) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},       {"uchar", PlyType::kUInt8},
      {"uint8", PlyType::kUInt8},   {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16}, {"uint16", PlyType::kUInt16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUInt32},     {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32}, {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [name, t] : kNames) {
    if (s == name) {
      *type = t;
      return true;
    }
  }
  return false;
}

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8: return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16: return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32: return 4;
    case PlyType::kFloat64: return 8;
  }
  return 1;
}

bool is_integer_type(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

// Parses one header line (already split into words) into `header`.
Status parse_header_line(const std::vector<std::string_view>& w, std::string_view name,
                         uint64_t line, PlyHeader* header) {
  auto fail = [&](std::string_view what) { return io::bad_input_at_line(name, line, what); };
  if (w.empty() || w[0] == "comment" || w[0] == "obj_info") return Status::ok_status();
  if (w[0] == "format") {
    if (w.size() < 3 || w[2] != "1.0") return fail("unsupported PLY format line");
    if (w[1] == "ascii") header->format = PlyFormat::kAscii;
    else if (w[1] == "binary_little_endian") header->format = PlyFormat::kBinaryLittleEndian;
    else if (w[1] == "binary_big_endian") header->format = PlyFormat::kBinaryBigEndian;
    else return fail("unknown PLY format '" + std::string(w[1]) + "'");
    return Status::ok_status();
  }
  if (w[0] == "element") {
    PlyElement e;
    if (w.size() != 3) return fail("malformed element line");
    e.name = std::string(w[1]);
    const auto r = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
    if (r.ec != std::errc() || r.ptr != w[2].data() + w[2].size()) {
      return fail("malformed element count");
    }
    header->elements.push_back(std::move(e));
    return Status::ok_status();
  }
  if (w[0] == "property") {
    if (header->elements.empty()) return fail("property before any element");
    PlyProperty p;
    if (w.size() == 5 && w[1] == "list") {
      p.is_list = true;
      if (!parse_type(w[2], &p.count_type) || !parse_type(w[3], &p.type)) {
        return fail("unknown property type");
      }
      if (!is_integer_type(p.count_type)) return fail("list count type must be an integer");
      p.name = std::string(w[4]);
    } else if (w.size() == 3) {
      if (!parse_type(w[1], &p.type)) return fail("unknown property type");
      p.name = std::string(w[2]);
    } else {
      return fail("malformed property line");
    }
    header->elements.back().properties.push_back(std::move(p));
    return Status::ok_status();
  }
  return fail("unknown header line '" + std::string(w[0].substr(0, 32)) + "'");
}

StatusOr<PlyHeader> parse_header(std::span<const uint8_t> bytes, std::string_view name) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  PlyHeader header;
  size_t pos = 0;
  bool saw_format = false;
  for (uint64_t line = 1;; ++line) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) return io::bad_input_in(name, "PLY header has no end_header");
    std::string_view l = text.substr(pos, nl - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    pos = nl + 1;
    const std::vector<std::string_view> w = split_words(l);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply") return io::bad_input_at_line(name, 1, "not a PLY file");
      continue;
    }
    if (!w.empty() && w[0] == "end_header") {
      if (!saw_format) return io::bad_input_at_line(name, line, "PLY header has no format line");
      header.data_offset = pos;
      header.lines = line;
      return header;
    }
    if (!w.empty() && w[0] == "format") saw_format = true;
    MC_RETURN_IF_ERROR(parse_header_line(w, name, line, &header));
  }
}

// Checks every element count against the bytes that follow the header.
Status check_counts(const PlyHeader& header, uint64_t data_bytes, std::string_view name) {
  uint64_t needed = 0;
  for (const PlyElement& e : header.elements) {
    uint64_t min_bytes = 0;
    for (const PlyProperty& p : e.properties) {
      if (header.format == PlyFormat::kAscii) min_bytes += 1;
      else min_bytes += type_size(p.is_list ? p.count_type : p.type);
    }
    if (min_bytes == 0) {
      if (e.count > UINT32_MAX) return io::bad_input_in(name, "element '" + e.name + "' count too large");
      continue;
    }
    if (e.count > data_bytes / min_bytes || needed + e.count * min_bytes > data_bytes) {
      return io::bad_input_in(name, "element '" + e.name + "' claims " + std::to_string(e.count) +
                                        " items but only " + std::to_string(data_bytes) +
                                        " data bytes follow the header");
    }
    needed += e.count * min_bytes;
  }
  return Status::ok_status();
}

// Reads values from the data section, in any of the three encodings.
class PlyCursor {
 public:
  PlyCursor(std::span<const uint8_t> data, PlyFormat format, std::string_view name,
            uint64_t first_line)
      : data_(data), format_(format), name_(name), line_(first_line) {}

  // Reads one value as a double (all PLY types are exact in a double).
  Status read(PlyType type, double* out);
  // Reads an integer value (a list count or index); floats are rejected.
  Status read_int(PlyType type, int64_t* out);
  Status skip_property(const PlyProperty& p);
  // Where the cursor is, for messages: "line N" (ascii) or "byte N" (binary).
  std::string where() const;

 private:
  Status read_binary(PlyType type, double* out);
  Status read_ascii(double* out);
  Status truncated() const { return io::bad_input_in(name_, "PLY data truncated at " + where()); }

  std::span<const uint8_t> data_;
  PlyFormat format_;
  std::string_view name_;
  size_t pos_ = 0;
  uint64_t line_;
};

std::string PlyCursor::where() const {
  if (format_ == PlyFormat::kAscii) return "line " + std::to_string(line_);
  return "data byte " + std::to_string(pos_);
}

template <typename T>
T load(const uint8_t* p, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

Status PlyCursor::read_binary(PlyType type, double* out) {
  const size_t n = type_size(type);
  if (data_.size() - pos_ < n) return truncated();
  const uint8_t* p = data_.data() + pos_;
  const bool be = format_ == PlyFormat::kBinaryBigEndian;
  switch (type) {
    case PlyType::kInt8: *out = load<int8_t>(p, be); break;
    case PlyType::kUInt8: *out = load<uint8_t>(p, be); break;
    case PlyType::kInt16: *out = load<int16_t>(p, be); break;
    case PlyType::kUInt16: *out = load<uint16_t>(p, be); break;
    case PlyType::kInt32: *out = load<int32_t>(p, be); break;
    case PlyType::kUInt32: *out = load<uint32_t>(p, be); break;
    case PlyType::kFloat32: *out = load<float>(p, be); break;
    case PlyType::kFloat64: *out = load<double>(p, be); break;
  }
  pos_ += n;
  return Status::ok_status();
}

Status PlyCursor::read_ascii(double* out) {
  while (pos_ < data_.size() && (data_[pos_] == ' ' || data_[pos_] == '\t' ||
                                 data_[pos_] == '\r' || data_[pos_] == '\n')) {
    if (data_[pos_] == '\n') ++line_;
    ++pos_;
  }
  if (pos_ >= data_.size()) return truncated();
  const char* begin = reinterpret_cast<const char*>(data_.data()) + pos_;
  const char* end = reinterpret_cast<const char*>(data_.data()) + data_.size();
  const char* p = begin;
  // Doubles first so that double properties keep their precision.
  if (*p == '+') ++p;
  const auto r = std::from_chars(p, end, *out);
  if (r.ec == std::errc::invalid_argument ||
      (r.ptr < end && !(*r.ptr == ' ' || *r.ptr == '\t' || *r.ptr == '\r' || *r.ptr == '\n'))) {
    return io::bad_input_in(name_, where() + ": malformed number");
  }
  if (r.ec == std::errc::result_out_of_range) {
    // Underflow ("1e-400") reads as 0; overflow as infinity, rejected where it matters.
    const std::string_view token(p, size_t(r.ptr - p));
    const size_t e = token.find_first_of("eE");
    *out = e != std::string_view::npos && e + 1 < token.size() && token[e + 1] == '-' ? 0.0
                                                                                    : HUGE_VAL;
  }
  pos_ += size_t(r.ptr - begin);
  return Status::ok_status();
}

Status PlyCursor::read(PlyType type, double* out) {
  return format_ == PlyFormat::kAscii ? read_ascii(out) : read_binary(type, out);
}

Status PlyCursor::read_int(PlyType type, int64_t* out) {
  if (!is_integer_type(type)) return io::bad_input_in(name_, where() + ": list of non-integers");
  double v = 0;
  MC_RETURN_IF_ERROR(read(type, &v));
  if (!(v == std::floor(v)) || std::fabs(v) > 4294967295.0) {
    return io::bad_input_in(name_, where() + ": malformed integer");
  }
  *out = int64_t(v);
  return Status::ok_status();
}

Status PlyCursor::skip_property(const PlyProperty& p) {
  if (!p.is_list && format_ != PlyFormat::kAscii) {
    if (data_.size() - pos_ < type_size(p.type)) return truncated();
    pos_ += type_size(p.type);
    return Status::ok_status();
  }
  double v = 0;
  if (!p.is_list) return read(p.type, &v);
  int64_t n = 0;
  MC_RETURN_IF_ERROR(read_int(p.count_type, &n));
  if (n < 0) return io::bad_input_in(name_, where() + ": negative list length");
  for (int64_t i = 0; i < n; ++i) MC_RETURN_IF_ERROR(read(p.type, &v));
  return Status::ok_status();
}

class PlyReader {
 public:
  PlyReader(std::span<const uint8_t> bytes, std::string_view name, ReadReport* report,
            VertexExtras* extras)
      : bytes_(bytes), name_(name), report_(report), extras_(extras) {}
  StatusOr<Mesh> read();

 private:
  Status read_vertices(const PlyElement& e, PlyCursor& c);
  Status read_faces(const PlyElement& e, size_t list_index, PlyCursor& c);
  Status skip_element(const PlyElement& e, PlyCursor& c);
  Status check_indices() const;

  std::span<const uint8_t> bytes_;
  std::string_view name_;
  ReadReport* report_;
  VertexExtras* extras_;
  Mesh mesh_;
  bool saw_vertices_ = false;
};

// double -> float without undefined behaviour: out-of-range values become +-infinity.
float to_float(double d) {
  if (std::isnan(d)) return std::numeric_limits<float>::quiet_NaN();
  if (d > double(std::numeric_limits<float>::max())) return std::numeric_limits<float>::infinity();
  if (d < -double(std::numeric_limits<float>::max())) {
    return -std::numeric_limits<float>::infinity();
  }
  return float(d);
}

int find_property(const PlyElement& e, std::string_view name) {
  for (size_t i = 0; i < e.properties.size(); ++i) {
    if (e.properties[i].name == name && !e.properties[i].is_list) return int(i);
  }
  return -1;
}

Status PlyReader::read_vertices(const PlyElement& e, PlyCursor& c) {
  const int xyz[3] = {find_property(e, "x"), find_property(e, "y"), find_property(e, "z")};
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) {
    return io::bad_input_in(name_, "element vertex lacks scalar x, y or z");
  }
  const int id_prop = find_property(e, "id");
  const int vel[3] = {find_property(e, "vx"), find_property(e, "vy"), find_property(e, "vz")};
  const bool want_ids = extras_ && id_prop >= 0;
  const bool want_vel = extras_ && vel[0] >= 0 && vel[1] >= 0 && vel[2] >= 0;
  if (e.count > UINT32_MAX) return io::bad_input_in(name_, "more than 2^32-1 vertices");
  mesh_.positions.reserve(e.count);
  if (want_ids) extras_->ids.reserve(e.count);
  if (want_vel) extras_->velocities.reserve(e.count);
  std::vector<double> values(e.properties.size());
  for (uint64_t v = 0; v < e.count; ++v) {
    for (size_t i = 0; i < e.properties.size(); ++i) {
      if (e.properties[i].is_list) MC_RETURN_IF_ERROR(c.skip_property(e.properties[i]));
      else MC_RETURN_IF_ERROR(c.read(e.properties[i].type, &values[i]));
    }
    const Vec3f p{to_float(values[xyz[0]]), to_float(values[xyz[1]]), to_float(values[xyz[2]])};
    if (!io::is_finite(p)) {
      return io::bad_input_in(name_, "vertex " + std::to_string(v) + " (" + c.where() +
                                         "): non-finite coordinate");
    }
    mesh_.positions.push_back(p);
    if (want_ids) {
      const double id = values[id_prop];
      if (!(id >= 0 && id <= 4294967295.0 && id == std::floor(id))) {
        return io::bad_input_in(name_, "vertex " + std::to_string(v) + ": id is not a uint32");
      }
      extras_->ids.push_back(uint32_t(id));
    }
    if (want_vel) {
      extras_->velocities.push_back(
          {to_float(values[vel[0]]), to_float(values[vel[1]]), to_float(values[vel[2]])});
    }
  }
  saw_vertices_ = true;
  return Status::ok_status();
}

Status PlyReader::read_faces(const PlyElement& e, size_t list_index, PlyCursor& c) {
  mesh_.triangles.reserve(e.count);
  std::vector<uint32_t> polygon;
  const PlyProperty& list = e.properties[list_index];
  for (uint64_t f = 0; f < e.count; ++f) {
    for (size_t i = 0; i < e.properties.size(); ++i) {
      if (i != list_index) {
        MC_RETURN_IF_ERROR(c.skip_property(e.properties[i]));
        continue;
      }
      int64_t n = 0;
      MC_RETURN_IF_ERROR(c.read_int(list.count_type, &n));
      if (n < 3) {
        return io::bad_input_in(name_, "face " + std::to_string(f) + " (" + c.where() +
                                           ") has fewer than 3 vertices");
      }
      polygon.clear();
      for (int64_t k = 0; k < n; ++k) {
        int64_t index = 0;
        MC_RETURN_IF_ERROR(c.read_int(list.type, &index));
        if (index < 0) {
          return io::bad_input_in(name_, "face " + std::to_string(f) + ": negative index");
        }
        polygon.push_back(uint32_t(index));
      }
      if (n > 3 && report_) ++report_->polygons_triangulated;
      for (size_t k = 1; k + 1 < polygon.size(); ++k) {
        mesh_.triangles.push_back({polygon[0], polygon[k], polygon[k + 1]});
      }
    }
  }
  return Status::ok_status();
}

Status PlyReader::skip_element(const PlyElement& e, PlyCursor& c) {
  for (uint64_t i = 0; i < e.count; ++i) {
    for (const PlyProperty& p : e.properties) MC_RETURN_IF_ERROR(c.skip_property(p));
  }
  return Status::ok_status();
}

// Counts the attributes that v1 drops, for the report.
void report_dropped(const PlyElement& e, ReadReport* report) {
  if (!report) return;
  auto has = [&](std::string_view n) { return find_property(e, n) >= 0; };
  if (has("nx")) report->dropped_normals += e.count;
  if (has("u") || has("s") || has("texture_u")) report->dropped_texcoords += e.count;
  if (has("red")) report->dropped_colors += e.count;
}

Status PlyReader::check_indices() const {
  for (size_t f = 0; f < mesh_.triangles.size(); ++f) {
    for (uint32_t i : mesh_.triangles[f]) {
      if (i >= mesh_.positions.size()) {
        return io::bad_input_in(name_, "triangle " + std::to_string(f) + ": index " +
                                           std::to_string(i) + " out of range (" +
                                           std::to_string(mesh_.positions.size()) +
                                           " vertices)");
      }
    }
  }
  return Status::ok_status();
}

StatusOr<Mesh> PlyReader::read() {
  MC_ASSIGN_OR_RETURN(PlyHeader header, parse_header(bytes_, name_));
  const std::span<const uint8_t> data = bytes_.subspan(header.data_offset);
  MC_RETURN_IF_ERROR(check_counts(header, data.size(), name_));
  PlyCursor cursor(data, header.format, name_, header.lines + 1);
  for (const PlyElement& e : header.elements) {
    if (e.name == "vertex" && !saw_vertices_) {
      report_dropped(e, report_);
      MC_RETURN_IF_ERROR(read_vertices(e, cursor));
      continue;
    }
    if (e.name == "face") {
      size_t list_index = e.properties.size();
      for (size_t i = 0; i < e.properties.size(); ++i) {
        const std::string& n = e.properties[i].name;
        if (e.properties[i].is_list && (n == "vertex_indices" || n == "vertex_index")) {
          list_index = i;
        }
      }
      if (list_index < e.properties.size()) {
        MC_RETURN_IF_ERROR(read_faces(e, list_index, cursor));
        continue;
      }
    }
    if (report_ && e.count > 0) {
      io::add_warning(report_, std::string(name_) + ": skipped element '" + e.name + "'");
    }
    MC_RETURN_IF_ERROR(skip_element(e, cursor));
  }
  if (!saw_vertices_) return io::bad_input_in(name_, "PLY file has no vertex element");
  MC_RETURN_IF_ERROR(check_indices());
  return std::move(mesh_);
}

Status check_extras(const std::string& path, const Mesh& mesh, const VertexExtras* extras) {
  if (!extras) return Status::ok_status();
  if (!extras->ids.empty() && extras->ids.size() != mesh.positions.size()) {
    return invalid_argument(path + ": " + std::to_string(extras->ids.size()) + " vertex ids for " +
                            std::to_string(mesh.positions.size()) + " vertices");
  }
  if (!extras->velocities.empty() && extras->velocities.size() != mesh.positions.size()) {
    return invalid_argument(path + ": " + std::to_string(extras->velocities.size()) +
                            " velocities for " + std::to_string(mesh.positions.size()) +
                            " vertices");
  }
  return Status::ok_status();
}

std::string ply_header(const Mesh& mesh, bool ids, bool velocities) {
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment meshcache\n";
  h += "element vertex " + std::to_string(mesh.positions.size()) + "\n";
  h += "property float x\nproperty float y\nproperty float z\n";
  if (ids) h += "property uint id\n";
  if (velocities) h += "property float vx\nproperty float vy\nproperty float vz\n";
  h += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  h += "property list uchar uint vertex_indices\nend_header\n";
  return h;
}

}  // namespace

StatusOr<Mesh> read_ply_bytes(std::span<const uint8_t> bytes, std::string_view name,
                              ReadReport* report, VertexExtras* extras) {
  try {
    if (extras) *extras = VertexExtras{};
    PlyReader reader(bytes, name, report, extras);
    return reader.read();
  } catch (const std::bad_alloc&) {
    return limit_exceeded(std::string(name) + ": out of memory while reading PLY");
  }
}

Status write_ply(const std::string& path, const Mesh& mesh, const VertexExtras* extras) {
  MC_RETURN_IF_ERROR(io::check_mesh_for_writing(path, mesh));
  MC_RETURN_IF_ERROR(check_extras(path, mesh, extras));
  const bool ids = extras && !extras->ids.empty();
  const bool vel = extras && !extras->velocities.empty();
  const std::string header = ply_header(mesh, ids, vel);
  std::vector<uint8_t> out(header.begin(), header.end());
  out.reserve(out.size() + mesh.positions.size() * (12 + (ids ? 4 : 0) + (vel ? 12 : 0)) +
              mesh.triangles.size() * 13);
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    for (float x : mesh.positions[v]) io::append_le(out, x);
    if (ids) io::append_le(out, extras->ids[v]);
    if (vel) {
      for (float x : extras->velocities[v]) io::append_le(out, x);
    }
  }
  for (const Triangle& t : mesh.triangles) {
    out.push_back(3);
    for (uint32_t i : t) io::append_le(out, i);
  }
  return fmt::write_file_atomic(path, out);
}

}  // namespace mc
