// Shared helpers for the codec tests: tiny synthetic meshes and a vertex-set comparison that
// does not depend on vertex order (Draco reorders vertices).
#pragma once

#include <algorithm>
#include <vector>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "codec/mesh.h"

namespace mc::test {

// The triangles of a w x h grid of quads, two triangles each, rows in order (the order a
// traversal gives); vertex (x, y) is y * (w + 1) + x.
inline std::vector<Triangle> quad_grid(uint32_t w, uint32_t h) {
  std::vector<Triangle> out;
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const uint32_t a = y * (w + 1) + x, b = a + 1, c = a + w + 1, d = c + 1;
      out.push_back({a, b, d});
      out.push_back({a, d, c});
    }
  return out;
}

// Closed UV sphere (genus 0) of `rings` x `segments`, centre c, radius r.
inline Mesh uv_sphere(float r, int rings, int segments, Vec3f c = {0, 0, 0}) {
  Mesh m;
  m.positions.push_back({c[0], c[1], c[2] + r});
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      m.positions.push_back({c[0] + float(r * std::sin(th) * std::cos(ph)),
                             c[1] + float(r * std::sin(th) * std::sin(ph)),
                             c[2] + float(r * std::cos(th))});
    }
  }
  m.positions.push_back({c[0], c[1], c[2] - r});
  const uint32_t south = uint32_t(m.positions.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j)
    m.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return m;
}

// A short "animation": a sphere whose radius and centre change, with a different tessellation
// every frame, so connectivity differs between frames.
inline std::vector<Mesh> wobbling_spheres(int frames) {
  std::vector<Mesh> seq;
  for (int f = 0; f < frames; ++f)
    seq.push_back(uv_sphere(1.0f + 0.05f * float(f), 10 + f % 3, 16 + 2 * (f % 2),
                            {0.1f * float(f), 0.0f, -0.05f * float(f)}));
  return seq;
}

// Largest distance from a vertex of `a` to the nearest vertex of `b`, per axis (L-infinity).
inline double max_vertex_offset(const Mesh& a, const Mesh& b) {
  double worst = 0.0;
  for (const Vec3f& p : a.positions) {
    double best = INFINITY;
    for (const Vec3f& q : b.positions) {
      double d = 0.0;
      for (int k = 0; k < 3; ++k) d = std::max(d, double(std::fabs(p[k] - q[k])));
      best = std::min(best, d);
    }
    worst = std::max(worst, best);
  }
  return worst;
}

// True when every vertex of `a` has a vertex of `b` within `bound` on every axis. A hash grid
// of cell size `bound` keeps it linear, so it runs on whole real frames.
inline bool every_vertex_near(const Mesh& a, const Mesh& b, double bound) {
  if (b.positions.empty()) return a.positions.empty();
  auto key = [&](const Vec3f& p, int dx, int dy, int dz) {
    const auto c = [&](int k, int d) { return int64_t(std::floor(p[k] / bound)) + d; };
    return (c(0, dx) * 73856093) ^ (c(1, dy) * 19349663) ^ (c(2, dz) * 83492791);
  };
  std::unordered_multimap<int64_t, uint32_t> grid;
  grid.reserve(b.positions.size());
  for (uint32_t i = 0; i < b.positions.size(); ++i) grid.emplace(key(b.positions[i], 0, 0, 0), i);
  for (const Vec3f& p : a.positions) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          auto [first, last] = grid.equal_range(key(p, dx, dy, dz));
          for (auto it = first; it != last && !found; ++it) {
            const Vec3f& q = b.positions[it->second];
            found = std::fabs(double(p[0]) - q[0]) <= bound &&
                    std::fabs(double(p[1]) - q[1]) <= bound &&
                    std::fabs(double(p[2]) - q[2]) <= bound;
          }
        }
    if (!found) return false;
  }
  return true;
}

// Draco's quantization step for `mesh` at `bits`: the largest box side over 2^bits - 1.
inline double draco_step(const Mesh& mesh, int bits) {
  const Box3f box = bounding_box(mesh);
  double range = 0.0;
  for (int k = 0; k < 3; ++k) range = std::max(range, double(box.max[k]) - double(box.min[k]));
  return range / double((1u << bits) - 1u);
}

// The per-axis error bound of Draco's quantization: half a step, plus float rounding of the
// dequantized coordinates (a few ulps of the largest coordinate).
inline double quantization_bound(const Mesh& mesh, int bits) {
  const Box3f box = bounding_box(mesh);
  double magnitude = 0.0;
  for (int k = 0; k < 3; ++k)
    magnitude = std::max({magnitude, std::fabs(double(box.min[k])), std::fabs(double(box.max[k]))});
  return 0.5 * draco_step(mesh, bits) + 4.0 * 1.1920929e-7 * magnitude;
}

// True when every undirected edge is used by exactly two triangles, once in each direction
// (a closed, consistently oriented, edge-manifold mesh: no crack, no fold-over seam).
inline bool every_edge_twice(const Mesh& m) {
  std::unordered_map<uint64_t, int> directed;
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint64_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (++directed[(a << 32) | b] > 1) return false;
    }
  for (const auto& [key, n] : directed)
    if (!directed.count(((key & 0xffffffffu) << 32) | (key >> 32))) return false;
  return !m.triangles.empty();
}

}  // namespace mc::test
