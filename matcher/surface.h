// Surface: the matcher's working mesh, built from plain arrays (positions, triangles), in
// double precision, with the adjacency every stage needs. The matcher includes nothing of
// codec/ or format/; callers hand it plain arrays and get plain data back.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

namespace mc::match {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<uint32_t, 3>;

// A point on a surface: triangle index and barycentric weights (w0 = 1 - u - v, w1 = u,
// w2 = v) of its corners. The thesis's §4.1 suggestion: seeds and maps address surface
// points, not only vertices.
struct SurfacePoint {
  uint32_t triangle = 0;
  double u = 0.0;
  double v = 0.0;
};

struct Surface {
  std::vector<Vec3> positions;
  std::vector<Tri> triangles;

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }

  Vec3 corner(uint32_t t, int k) const { return positions[triangles[t][size_t(k)]]; }
  Vec3 point(const SurfacePoint& p) const {
    return (1.0 - p.u - p.v) * corner(p.triangle, 0) + p.u * corner(p.triangle, 1) +
           p.v * corner(p.triangle, 2);
  }
  // Unnormalised normal: (b - a) x (c - a), length = twice the area.
  Vec3 triangle_cross(uint32_t t) const {
    return (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  }
  double triangle_area(uint32_t t) const { return 0.5 * triangle_cross(t).norm(); }
  double area() const;
};

// Closest point on triangle (a, b, c) to p (Ericson, "Real-Time Collision Detection", 2005,
// §5.1.5: Voronoi regions of the corners, edges and face), as barycentric weights (u, v) of b
// and c, and the feature it lies on: 0..2 the corners a, b, c; 3, 4, 5 the edges (a,b), (b,c),
// (c,a); 6 the interior. A degenerate triangle gives its first corner.
struct TriangleProjection {
  double u = 0.0, v = 0.0;
  int feature = 0;
  Vec3 point(const Vec3& a, const Vec3& b, const Vec3& c) const {
    return a + u * (b - a) + v * (c - a);
  }
};
// Inline: the inner loop of every closest-point search.
inline TriangleProjection project_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                              const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {0, 0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {1, 0, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {d1 / (d1 - d3), 0, 3};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 1, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {0, d2 / (d2 - d6), 5};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {1 - w, w, 4};
  }
  const double sum = va + vb + vc;
  if (!(sum > 0) || !std::isfinite(sum)) return {0, 0, 0};  // degenerate: first corner
  return {vb / sum, vc / sum, 6};
}

// Builds a Surface from interleaved float xyz and uint32 index triples.
Surface surface_from_arrays(std::span<const std::array<float, 3>> positions,
                            std::span<const Tri> triangles);

// Area-weighted vertex normals (unit length; zero for isolated vertices).
std::vector<Vec3> vertex_normals(const Surface& s);

// Compressed adjacency: the neighbours of item i are items[offsets[i] .. offsets[i+1]).
struct Adjacency {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> items;
  std::span<const uint32_t> of(size_t i) const {
    return {items.data() + offsets[i], items.data() + offsets[i + 1]};
  }
};

// Vertex -> neighbouring vertices (sorted, unique). Vertex -> incident triangles.
Adjacency vertex_neighbours(const Surface& s);
Adjacency vertex_triangles(const Surface& s);

}  // namespace mc::match
