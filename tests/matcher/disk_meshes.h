// Synthetic open patches for the §4.2-4.3 tests (parametrization, alignment, map, error):
// height-field grids, a spherical cap, and malformed patches (non-manifold fan, annulus,
// punctured torus) that must be rejected.
#pragma once

#include <cmath>
#include <functional>

#include "matcher/surface.h"

namespace mc::match::test {

// n x n quads over [x0, x0 + size]^2 with height z = h(x, y), counter-clockwise seen from +z.
inline Surface grid_patch(int n, double size = 1.0,
                          const std::function<double(double, double)>& h = nullptr,
                          double x0 = 0.0, double y0 = 0.0) {
  Surface s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = x0 + size * i / n, y = y0 + size * j / n;
      s.positions.push_back({x, y, h ? h(x, y) : 0.0});
    }
  auto id = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

// Wavy height field used as a "corpus-like" curved patch.
inline double wave(double x, double y) { return 0.15 * std::sin(3.0 * x) * std::cos(2.0 * y); }

// Spherical cap of radius r and opening half-angle `angle` around +z, `rings` x `segments`.
inline Surface spherical_cap(double r, double angle, int rings, int segments) {
  Surface s;
  s.positions.push_back({0, 0, r});
  for (int i = 1; i <= rings; ++i) {
    const double th = angle * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * M_PI * j / segments;
      s.positions.push_back({r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph),
                             r * std::cos(th)});
    }
  }
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      s.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  return s;
}

// Two fans glued at one vertex only: a non-manifold vertex (two boundary loops through it).
inline Surface bowtie() {
  Surface s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  s.triangles = {{0, 1, 2}, {0, 3, 4}};
  return s;
}

// Grid with its centre quad removed: two boundary loops, Euler characteristic 0.
inline Surface annulus(int n = 4) {
  Surface s = grid_patch(n);
  const int c = n / 2;
  const size_t quad = size_t(2 * (c * n + c));
  s.triangles.erase(s.triangles.begin() + long(quad), s.triangles.begin() + long(quad) + 2);
  return s;
}

// Torus grid with one quad removed: one boundary loop but genus 1 (Euler characteristic -1).
inline Surface punctured_torus(int n = 8, int m = 6) {
  Surface s;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      s.positions.push_back({(2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u),
                             std::sin(v)});
    }
  auto id = [&](int i, int j) { return uint32_t((j % m) * n + (i % n)); };
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      if (i == 0 && j == 0) continue;
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

}  // namespace mc::match::test
