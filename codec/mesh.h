// Mesh: the frame type of meshcache. A triangle mesh with float positions, as read from a
// cache file and as decoded from a stream. Attributes other than positions are not coded in
// format v1 (readers report when they drop normals or texture coordinates).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mc {

using Vec3f = std::array<float, 3>;
using Triangle = std::array<uint32_t, 3>;

struct Mesh {
  std::vector<Vec3f> positions;
  std::vector<Triangle> triangles;

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }
};

// Axis-aligned bounding box; `valid()` is false for a box that contains no point.
struct Box3f {
  Vec3f min{0, 0, 0};
  Vec3f max{0, 0, 0};
  bool has_points = false;

  bool valid() const { return has_points; }
  void extend(const Vec3f& p) {
    if (!has_points) {
      min = max = p;
      has_points = true;
      return;
    }
    for (int a = 0; a < 3; ++a) {
      if (p[a] < min[a]) min[a] = p[a];
      if (p[a] > max[a]) max[a] = p[a];
    }
  }
  void extend(const Box3f& b) {
    if (b.has_points) {
      extend(b.min);
      extend(b.max);
    }
  }
  // Length of the diagonal; 0 for an empty box.
  double diagonal() const;
};

Box3f bounding_box(const Mesh& mesh);

}  // namespace mc
