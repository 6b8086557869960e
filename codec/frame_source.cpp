// Frame sources: natural sort and the expansion of directories, globs (POSIX glob(3)),
// printf patterns and file lists into ordered frame file lists (see frame_source.h).
#include "codec/frame_source.h"

#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <system_error>

namespace mc {
namespace {

namespace fs = std::filesystem;

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Compares the digit runs starting at a[i] and b[j] by value; advances i and j past them.
// Returns <0, 0, >0.
int compare_numbers(std::string_view a, size_t& i, std::string_view b, size_t& j) {
  while (i < a.size() && a[i] == '0' && i + 1 < a.size() && is_digit(a[i + 1])) ++i;
  while (j < b.size() && b[j] == '0' && j + 1 < b.size() && is_digit(b[j + 1])) ++j;
  size_t ie = i, je = j;
  while (ie < a.size() && is_digit(a[ie])) ++ie;
  while (je < b.size() && is_digit(b[je])) ++je;
  int result = 0;
  if (ie - i != je - j) {
    result = ie - i < je - j ? -1 : 1;
  } else {
    const int c = a.substr(i, ie - i).compare(b.substr(j, je - j));
    result = c < 0 ? -1 : (c > 0 ? 1 : 0);
  }
  i = ie;
  j = je;
  return result;
}

// A printf pattern: the text around one %d / %Nd / %0Nd.
struct Pattern {
  std::string prefix, suffix;
  int width = 0;
  bool zero_pad = false;
  std::string format(uint64_t index) const {
    std::string digits = std::to_string(index);
    if (digits.size() < size_t(width)) {
      digits.insert(0, size_t(width) - digits.size(), zero_pad ? '0' : ' ');
    }
    return prefix + digits + suffix;
  }
};

// Finds one "%[0][width]d" in `s` ("%%" is a literal '%'). nullopt: no directive; an error
// Status for malformed or multiple directives.
StatusOr<std::optional<Pattern>> parse_pattern(const std::string& s) {
  std::optional<Pattern> found;
  std::string literal;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      literal.push_back(s[i]);
      continue;
    }
    if (i + 1 < s.size() && s[i + 1] == '%') {
      literal.push_back('%');
      ++i;
      continue;
    }
    size_t j = i + 1;
    Pattern p;
    if (j < s.size() && s[j] == '0') p.zero_pad = true;
    while (j < s.size() && is_digit(s[j]) && j - i <= 3) p.width = p.width * 10 + (s[j++] - '0');
    if (j >= s.size() || s[j] != 'd') {
      return StatusOr<std::optional<Pattern>>(
          invalid_argument(s + ": unsupported printf directive (use %d, %4d or %04d)"));
    }
    if (found) {
      return StatusOr<std::optional<Pattern>>(
          invalid_argument(s + ": more than one %d directive"));
    }
    p.prefix = literal;
    literal.clear();
    found = p;
    i = j;
  }
  if (found) found->suffix = literal;
  return found;
}

bool is_regular_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

StatusOr<std::vector<std::string>> expand_pattern(const std::string& input, const Pattern& p) {
  std::vector<std::string> files;
  uint64_t index = is_regular_file(p.format(0)) ? 0 : 1;
  for (; is_regular_file(p.format(index)); ++index) files.push_back(p.format(index));
  if (files.empty()) {
    return io_error(input + ": no file matches the pattern (tried indices 0 and 1)");
  }
  return files;
}

StatusOr<std::vector<std::string>> expand_directory(const std::string& input) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(input, ec)) {
    std::error_code ec2;
    const std::string path = entry.path().string();
    if (entry.is_regular_file(ec2) && has_mesh_extension(path)) files.push_back(path);
  }
  if (ec) return io_error(input + ": cannot list directory: " + ec.message());
  if (files.empty()) {
    return io_error(input + ": directory holds no .obj, .ply, .stl, .gltf or .glb files");
  }
  std::sort(files.begin(), files.end(), natural_less);
  return files;
}

StatusOr<std::vector<std::string>> expand_glob(const std::string& input) {
  glob_t g{};
  const int rc = ::glob(input.c_str(), 0, nullptr, &g);
  std::vector<std::string> files;
  if (rc == 0) {
    for (size_t i = 0; i < g.gl_pathc; ++i) {
      if (is_regular_file(g.gl_pathv[i])) files.emplace_back(g.gl_pathv[i]);
    }
  }
  globfree(&g);
  if (rc != 0 && rc != GLOB_NOMATCH) return io_error(input + ": glob failed");
  if (files.empty()) return io_error(input + ": no file matches the glob");
  std::sort(files.begin(), files.end(), natural_less);
  return files;
}

bool has_glob_chars(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

StatusOr<std::vector<std::string>> expand_one(const std::string& input) {
  if (input.empty()) return invalid_argument("empty frame input");
  if (is_regular_file(input)) return std::vector<std::string>{input};
  std::error_code ec;
  if (fs::is_directory(input, ec)) return expand_directory(input);
  MC_ASSIGN_OR_RETURN(std::optional<Pattern> pattern, parse_pattern(input));
  if (pattern) return expand_pattern(input, *pattern);
  if (has_glob_chars(input)) return expand_glob(input);
  return io_error(input + ": no such file or directory");
}

}  // namespace

bool natural_less(std::string_view a, std::string_view b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      const int c = compare_numbers(a, i, b, j);
      if (c != 0) return c < 0;
      continue;
    }
    if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
    ++i;
    ++j;
  }
  if ((i < a.size()) != (j < b.size())) return j < b.size();  // a prefix of b comes first
  return a < b;  // equal by value ("01" vs "1"): byte order keeps the order total
}

bool has_mesh_extension(std::string_view path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string_view::npos || path.find('/', dot) != std::string_view::npos) return false;
  std::string ext(path.substr(dot));
  for (char& c : ext) {
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  }
  return ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".gltf" || ext == ".glb";
}

StatusOr<std::vector<std::string>> expand_frame_inputs(const std::vector<std::string>& inputs) {
  if (inputs.empty()) return invalid_argument("no frame inputs given");
  std::vector<std::string> files;
  for (const std::string& input : inputs) {
    MC_ASSIGN_OR_RETURN(std::vector<std::string> more, expand_one(input));
    files.insert(files.end(), more.begin(), more.end());
  }
  return files;
}

}  // namespace mc
