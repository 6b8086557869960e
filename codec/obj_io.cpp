// Wavefront OBJ reader and writer. The reader is hand-written for speed (no iostreams; floats
// through std::from_chars, which GCC 12 implements with the Eisel-Lemire / fast_float
// algorithm): `v` and `f` statements with the `v`, `v/vt`, `v//vn` and `v/vt/vn` index forms,
// negative (relative) indices, polygons fan-triangulated, `vt`/`vn`/vertex colours counted as
// dropped, grouping and material statements ignored, comments, CRLF and `\` line
// continuations. Memory is reserved from the text size, never from anything the file claims.
#include <algorithm>
#include <charconv>
#include <cstring>

#include "codec/mesh_io.h"
#include "codec/mesh_io_internal.h"
#include "format/file_io.h"

namespace mc {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

const char* skip_space(const char* p, const char* end) {
  while (p < end && is_space(*p)) ++p;
  return p;
}

// Statements that carry no geometry v1 codes and are ignored without a warning.
bool is_ignored_keyword(std::string_view k) {
  return k == "o" || k == "g" || k == "s" || k == "usemtl" || k == "mtllib" || k == "vp" ||
         k == "usemap" || k == "maplib" || k == "lod" || k == "shadow_obj" || k == "trace_obj" ||
         k == "bevel" || k == "c_interp" || k == "d_interp" || k == "mg";
}

class ObjParser {
 public:
  ObjParser(std::string_view text, std::string_view name, ReadReport* report)
      : text_(text), name_(name), report_(report) {}

  StatusOr<Mesh> parse();

 private:
  bool next_line(std::string_view* line);
  Status parse_line(std::string_view line);
  Status parse_vertex(const char* p, const char* end);
  Status parse_face(const char* p, const char* end);
  Status parse_index(const char*& p, const char* end, uint32_t* out);
  Status skip_optional_index(const char*& p, const char* end);
  Status check_forward_indices() const;
  Status error(std::string_view what) const { return io::bad_input_at_line(name_, line_, what); }
  void skip_statement(std::string_view keyword);

  std::string_view text_;
  std::string_view name_;
  ReadReport* report_;
  size_t pos_ = 0;
  uint64_t line_ = 0;       // number of the line being parsed (first physical line)
  uint64_t next_line_ = 1;  // number of the next physical line
  std::string joined_;      // a logical line made of `\`-continued physical lines
  std::vector<uint32_t> polygon_;
  Mesh mesh_;
  uint32_t max_index_ = 0;  // largest positive index seen, checked once all `v` are read
  uint64_t max_index_line_ = 0;
  bool any_positive_index_ = false;
};

// Returns the next logical line (without its end-of-line), joining `\` continuations.
bool ObjParser::next_line(std::string_view* line) {
  if (pos_ >= text_.size()) return false;
  line_ = next_line_;
  bool joining = false;
  while (pos_ < text_.size()) {
    const char* begin = text_.data() + pos_;
    const size_t left = text_.size() - pos_;
    const void* nl = std::memchr(begin, '\n', left);
    const size_t len = nl ? size_t(static_cast<const char*>(nl) - begin) : left;
    pos_ += nl ? len + 1 : len;
    ++next_line_;
    std::string_view piece(begin, len);
    if (!piece.empty() && piece.back() == '\r') piece.remove_suffix(1);
    const bool continued = !piece.empty() && piece.back() == '\\';
    if (continued) piece.remove_suffix(1);
    if (!continued && !joining) {
      *line = piece;
      return true;
    }
    if (!joining) joined_.clear();
    joining = true;
    joined_.append(piece);
    joined_.push_back(' ');
    if (!continued) break;
  }
  *line = joined_;
  return true;
}

// Counts lines starting with "v " and "f " (a cheap pass that saves regrowing the arrays,
// which costs more than the pass on large files). Bounded by the text, not by its claims.
void count_statements(std::string_view text, size_t* vertices, size_t* faces) {
  size_t v = 0, f = 0;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p + 1 < end) {
    if (p[1] == ' ' || p[1] == '\t') {
      v += p[0] == 'v';
      f += p[0] == 'f';
    }
    const void* nl = std::memchr(p, '\n', size_t(end - p));
    if (!nl) break;
    p = static_cast<const char*>(nl) + 1;
  }
  *vertices = v;
  *faces = f;
}

StatusOr<Mesh> ObjParser::parse() {
  size_t vertices = 0, faces = 0;
  count_statements(text_, &vertices, &faces);
  mesh_.positions.reserve(vertices);
  mesh_.triangles.reserve(faces);
  std::string_view line;
  while (next_line(&line)) MC_RETURN_IF_ERROR(parse_line(line));
  MC_RETURN_IF_ERROR(check_forward_indices());
  return std::move(mesh_);
}

Status ObjParser::parse_line(std::string_view line) {
  const char* p = skip_space(line.data(), line.data() + line.size());
  const char* end = line.data() + line.size();
  if (p == end || *p == '#') return Status::ok_status();
  const char* k = p;
  while (p < end && !is_space(*p) && *p != '#') ++p;
  const std::string_view keyword(k, size_t(p - k));
  if (keyword == "v") return parse_vertex(p, end);
  if (keyword == "f") return parse_face(p, end);
  if (keyword == "vt") {
    if (report_) ++report_->dropped_texcoords;
  } else if (keyword == "vn") {
    if (report_) ++report_->dropped_normals;
  } else if (!is_ignored_keyword(keyword)) {
    skip_statement(keyword);
  }
  return Status::ok_status();
}

void ObjParser::skip_statement(std::string_view keyword) {
  if (!report_) return;
  ++report_->skipped_lines;
  io::add_warning(report_, std::string(name_) + ":" + std::to_string(line_) +
                               ": skipped unsupported statement '" +
                               std::string(keyword.substr(0, 32)) + "'");
}

Status ObjParser::parse_vertex(const char* p, const char* end) {
  Vec3f v;
  for (int a = 0; a < 3; ++a) {
    p = skip_space(p, end);
    const io::FloatParse r = io::parse_float(p, end, &v[a]);
    if (r == io::FloatParse::kMalformed) return error("malformed vertex coordinate");
    if (r == io::FloatParse::kNonFinite) return error("non-finite vertex coordinate");
  }
  // Optional w (1 value) or vertex colour r g b [a] (3 or 4 values); checked, not kept.
  int extra = 0;
  for (p = skip_space(p, end); p < end && *p != '#'; p = skip_space(p, end)) {
    float ignored;
    if (io::parse_float(p, end, &ignored) != io::FloatParse::kOk) {
      return error("malformed value after vertex coordinates");
    }
    ++extra;
  }
  if (extra >= 3 && report_) ++report_->dropped_colors;
  if (mesh_.positions.size() >= UINT32_MAX) return error("more than 2^32-1 vertices");
  mesh_.positions.push_back(v);
  return Status::ok_status();
}

// Reads an optionally signed decimal integer of at most 18 digits (faster than from_chars on
// the hot face path). Returns false when there are no digits or too many.
bool parse_int(const char*& p, const char* end, int64_t* out) {
  bool negative = false;
  if (p < end && (*p == '-' || *p == '+')) negative = *p++ == '-';
  const char* first = p;
  uint64_t v = 0;
  while (p < end && unsigned(*p - '0') < 10u) v = v * 10 + uint64_t(*p++ - '0');
  if (p == first || p - first > 18) return false;
  *out = negative ? -int64_t(v) : int64_t(v);
  return true;
}

// One index of a face corner: 1-based, or negative counting back from the last vertex.
Status ObjParser::parse_index(const char*& p, const char* end, uint32_t* out) {
  int64_t i = 0;
  if (!parse_int(p, end, &i)) return error("malformed face index");
  if (i == 0) return error("face index 0 (OBJ indices start at 1)");
  if (i < 0) {
    const int64_t resolved = int64_t(mesh_.positions.size()) + i;
    if (resolved < 0) return error("relative face index " + std::to_string(i) + " out of range");
    *out = uint32_t(resolved);
    return Status::ok_status();
  }
  if (i > int64_t(UINT32_MAX)) return error("face index " + std::to_string(i) + " out of range");
  *out = uint32_t(i - 1);
  if (!any_positive_index_ || *out > max_index_) {
    max_index_ = *out;
    max_index_line_ = line_;
    any_positive_index_ = true;
  }
  return Status::ok_status();
}

// The "/vt" or "/vt/vn" or "//vn" part of a corner: must be well-formed, values unused.
Status ObjParser::skip_optional_index(const char*& p, const char* end) {
  if (p >= end || *p != '/') return Status::ok_status();
  ++p;
  if (p < end && *p == '/') return Status::ok_status();  // "//vn": caller parses vn
  int64_t ignored = 0;
  if (!parse_int(p, end, &ignored)) return error("malformed texture coordinate index");
  return Status::ok_status();
}

Status ObjParser::parse_face(const char* p, const char* end) {
  polygon_.clear();
  for (p = skip_space(p, end); p < end && *p != '#'; p = skip_space(p, end)) {
    uint32_t index = 0;
    MC_RETURN_IF_ERROR(parse_index(p, end, &index));
    if (p < end && *p == '/') {
      MC_RETURN_IF_ERROR(skip_optional_index(p, end));  // "/vt" or "/"
      MC_RETURN_IF_ERROR(skip_optional_index(p, end));  // "/vn"
    }
    if (p < end && !is_space(*p) && *p != '#') return error("malformed face corner");
    polygon_.push_back(index);
  }
  if (polygon_.size() < 3) return error("face with fewer than 3 vertices");
  if (polygon_.size() > 3 && report_) ++report_->polygons_triangulated;
  for (size_t i = 1; i + 1 < polygon_.size(); ++i) {
    mesh_.triangles.push_back({polygon_[0], polygon_[i], polygon_[i + 1]});
  }
  return Status::ok_status();
}

Status ObjParser::check_forward_indices() const {
  if (!any_positive_index_ || max_index_ < mesh_.positions.size()) return Status::ok_status();
  return io::bad_input_at_line(name_, max_index_line_,
                               "face index " + std::to_string(uint64_t(max_index_) + 1) +
                                   " out of range (" + std::to_string(mesh_.positions.size()) +
                                   " vertices)");
}

// Appends "prefix a b c\n" for one vertex or face.
void append_obj_line(std::string& out, char prefix, const Vec3f& v) {
  char buf[112];
  char* p = buf;
  *p++ = prefix;
  for (float x : v) {
    *p++ = ' ';
    p = io::format_float(p, x);
  }
  *p++ = '\n';
  out.append(buf, size_t(p - buf));
}

void append_face_line(std::string& out, const Triangle& t) {
  char buf[48];
  char* p = buf;
  *p++ = 'f';
  for (uint32_t i : t) {
    *p++ = ' ';
    p = std::to_chars(p, buf + sizeof buf, uint64_t(i) + 1).ptr;
  }
  *p++ = '\n';
  out.append(buf, size_t(p - buf));
}

}  // namespace

StatusOr<Mesh> read_obj_text(std::string_view text, std::string_view name, ReadReport* report) {
  try {
    ObjParser parser(text, name, report);
    return parser.parse();
  } catch (const std::bad_alloc&) {
    return limit_exceeded(std::string(name) + ": out of memory while reading OBJ");
  }
}

Status write_obj(const std::string& path, const Mesh& mesh) {
  MC_RETURN_IF_ERROR(io::check_mesh_for_writing(path, mesh));
  MC_ASSIGN_OR_RETURN(fmt::AtomicFile file, fmt::AtomicFile::create(path));
  std::string chunk;
  constexpr size_t kFlushBytes = size_t(1) << 20;
  chunk.reserve(kFlushBytes + 256);
  auto flush = [&]() -> Status {
    Status s = file.write(chunk.data(), chunk.size());
    chunk.clear();
    return s;
  };
  chunk += "# meshcache OBJ\n";
  for (const Vec3f& v : mesh.positions) {
    append_obj_line(chunk, 'v', v);
    if (chunk.size() >= kFlushBytes) MC_RETURN_IF_ERROR(flush());
  }
  for (const Triangle& t : mesh.triangles) {
    append_face_line(chunk, t);
    if (chunk.size() >= kFlushBytes) MC_RETURN_IF_ERROR(flush());
  }
  MC_RETURN_IF_ERROR(flush());
  return file.commit();
}

}  // namespace mc
