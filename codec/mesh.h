// Mesh: the frame type of meshcache. A triangle mesh with float positions, as read from a
// cache file and as decoded from a stream. Attributes other than positions are not coded in
// format v1 (readers report when they drop normals or texture coordinates).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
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

// The triangles at each vertex, by a counting sort of the corners: vertex v's are `at(v)`,
// ascending (a triangle with a corner twice is there twice). The flood of format 1.7 and the
// reuse splits of 1.8 read one.
struct VertexTriangles {
  std::vector<uint32_t> first;      // vertex count + 1 offsets into `triangles`
  std::vector<uint32_t> triangles;  // triangle indices

  std::span<const uint32_t> at(uint32_t v) const {
    if (size_t(v) + 1 >= first.size()) return {};
    return std::span<const uint32_t>(triangles).subspan(first[v], first[v + 1] - first[v]);
  }
};

// The incidence of `triangles` over vertices 0..vertices-1 (corners at or past `vertices` are
// left out).
VertexTriangles vertex_triangles(std::span<const Triangle> triangles, size_t vertices);
// The same of just the triangles f with only[f] != 0 (those past the end of `only` left out).
VertexTriangles vertex_triangles(std::span<const Triangle> triangles, size_t vertices,
                                 std::span<const uint32_t> only);

}  // namespace mc
