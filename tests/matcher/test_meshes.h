// Tiny synthetic meshes shared by the matcher tests (pmp-style helpers).
#pragma once

#include <cmath>

#include "matcher/surface.h"

namespace mc::match::test {

// Regular tetrahedron centred at the origin, outward (counter-clockwise) orientation.
inline Surface tetrahedron() {
  Surface s;
  s.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  s.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  return s;
}

// UV sphere of radius r with `rings` x `segments` quads split into triangles (closed, genus 0).
inline Surface uv_sphere(double r, int rings, int segments) {
  Surface s;
  s.positions.push_back({0, 0, r});
  for (int i = 1; i < rings; ++i) {
    const double th = M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      s.positions.push_back({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                             r * std::cos(th)});
    }
  }
  s.positions.push_back({0, 0, -r});
  const uint32_t south = uint32_t(s.positions.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      s.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j)
    s.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return s;
}

}  // namespace mc::match::test
