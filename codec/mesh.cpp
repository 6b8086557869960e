#include "codec/mesh.h"

#include <algorithm>
#include <cmath>

namespace mc {

double Box3f::diagonal() const {
  if (!has_points) return 0.0;
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = double(max[a]) - double(min[a]);
    s += d * d;
  }
  return std::sqrt(s);
}

Box3f bounding_box(const Mesh& mesh) {
  Box3f box;
  for (const Vec3f& p : mesh.positions) box.extend(p);
  return box;
}

namespace {

// `take(f)`: whether triangle f is listed.
template <typename Take>
VertexTriangles incidence(std::span<const Triangle> triangles, size_t n, Take take) {
  VertexTriangles out;
  out.first.assign(n + 1, 0);
  for (size_t f = 0; f < triangles.size(); ++f)
    if (take(f))
      for (uint32_t v : triangles[f])
        if (v < n) ++out.first[v + 1];
  for (size_t v = 0; v < n; ++v) out.first[v + 1] += out.first[v];
  out.triangles.resize(out.first[n]);
  // Fills from first[v] on, then shifts back: first[v] ends where first[v + 1] began.
  for (size_t f = 0; f < triangles.size(); ++f)
    if (take(f))
      for (uint32_t v : triangles[f])
        if (v < n) out.triangles[out.first[v]++] = uint32_t(f);
  for (size_t v = n; v > 0; --v) out.first[v] = out.first[v - 1];
  out.first[0] = 0;
  return out;
}

}  // namespace

VertexTriangles vertex_triangles(std::span<const Triangle> triangles, size_t vertices) {
  return incidence(triangles, vertices, [](size_t) { return true; });
}

VertexTriangles vertex_triangles(std::span<const Triangle> triangles, size_t vertices,
                                 std::span<const uint32_t> only) {
  return incidence(triangles.first(std::min(triangles.size(), only.size())), vertices,
                   [&](size_t f) { return only[f] != 0; });
}

}  // namespace mc
