#include "matcher/surface.h"

#include <algorithm>
#include <cmath>

namespace mc::match {

double Surface::area() const {
  double a = 0.0;
  for (uint32_t t = 0; t < triangle_count(); ++t) a += triangle_area(t);
  return a;
}

Surface surface_from_arrays(std::span<const std::array<float, 3>> positions,
                            std::span<const Tri> triangles) {
  Surface s;
  s.positions.reserve(positions.size());
  for (const auto& p : positions) s.positions.emplace_back(p[0], p[1], p[2]);
  s.triangles.assign(triangles.begin(), triangles.end());
  return s;
}

std::vector<Vec3> vertex_normals(const Surface& s) {
  std::vector<Vec3> n(s.vertex_count(), Vec3::Zero());
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    const Vec3 c = s.triangle_cross(t);  // area weighting: |c| = 2A
    for (uint32_t v : s.triangles[t]) n[v] += c;
  }
  for (Vec3& x : n) {
    const double len = x.norm();
    x = len > 0.0 ? Vec3(x / len) : Vec3::Zero();
  }
  return n;
}

namespace {

Adjacency build_adjacency(size_t count, const std::vector<std::pair<uint32_t, uint32_t>>& pairs,
                          bool unique) {
  Adjacency a;
  a.offsets.assign(count + 1, 0);
  for (const auto& [i, j] : pairs) ++a.offsets[i + 1];
  for (size_t i = 0; i < count; ++i) a.offsets[i + 1] += a.offsets[i];
  a.items.resize(pairs.size());
  std::vector<uint32_t> fill(a.offsets.begin(), a.offsets.end() - 1);
  for (const auto& [i, j] : pairs) a.items[fill[i]++] = j;
  if (!unique) return a;
  // Sort and deduplicate every row, then compact.
  std::vector<uint32_t> offsets(count + 1, 0);
  size_t out = 0;
  for (size_t i = 0; i < count; ++i) {
    auto first = a.items.begin() + a.offsets[i];
    auto last = a.items.begin() + a.offsets[i + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    offsets[i] = uint32_t(out);
    out = size_t(std::copy(first, last, a.items.begin() + long(out)) - a.items.begin());
  }
  offsets[count] = uint32_t(out);
  a.items.resize(out);
  a.offsets = std::move(offsets);
  return a;
}

}  // namespace

Adjacency vertex_neighbours(const Surface& s) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  pairs.reserve(s.triangle_count() * 6);
  for (const Tri& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a == b) continue;
      pairs.emplace_back(a, b);
      pairs.emplace_back(b, a);
    }
  return build_adjacency(s.vertex_count(), pairs, true);
}

Adjacency vertex_triangles(const Surface& s) {
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  pairs.reserve(s.triangle_count() * 3);
  for (uint32_t t = 0; t < s.triangle_count(); ++t)
    for (uint32_t v : s.triangles[t]) pairs.emplace_back(v, t);
  return build_adjacency(s.vertex_count(), pairs, true);
}

}  // namespace mc::match
