// Helpers of the mesh I/O tests: tiny meshes, byte buffers from strings, and a temporary
// directory removed when the test ends.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "codec/mesh.h"

namespace mc::test {

// A unit square split into two triangles, plus an apex: 5 vertices, 4 triangles (a pyramid
// without its base's second half would be odd; this is an open square pyramid).
inline Mesh square_pyramid() {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 0.7071f}};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  return m;
}

// Values that do not survive a careless float round trip.
inline Mesh awkward_values() {
  Mesh m;
  m.positions = {{0.1f, -1e-7f, 3.4028235e38f},
                 {1.17549435e-38f, 1.4e-45f, -123456.789f},
                 {16777217.0f, 0.333333343f, -0.0f}};
  m.triangles = {{0, 1, 2}};
  return m;
}

inline std::vector<uint8_t> bytes_of(std::string_view s) {
  return std::vector<uint8_t>(s.begin(), s.end());
}

inline bool same_mesh(const Mesh& a, const Mesh& b) {
  return a.positions == b.positions && a.triangles == b.triangles;
}

// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("mc_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace mc::test
