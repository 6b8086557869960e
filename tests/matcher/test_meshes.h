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

// Shared-by-preprocess helpers (manifold and patch tests): append-only below.
namespace mc::match::test {

// Open cone: apex 0 over a ring of `segments` vertices (a disk, one boundary loop, chi = 1).
inline Surface open_cone(int segments = 8, double height = 1.0) {
  Surface s;
  s.positions.push_back({0, 0, height});
  for (int j = 0; j < segments; ++j) {
    const double ph = 2 * M_PI * j / segments;
    s.positions.push_back({std::cos(ph), std::sin(ph), 0});
  }
  for (int j = 0; j < segments; ++j)
    s.triangles.push_back({0, uint32_t(1 + j), uint32_t(1 + (j + 1) % segments)});
  return s;
}

// Three triangles on the edge (0, 1): one nonmanifold edge.
inline Surface non_manifold_edge() {
  Surface s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  s.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  return s;
}

// Bow-tie: two triangles meeting only at vertex 0 (a nonmanifold vertex, one component).
inline Surface non_manifold_vertex() {
  Surface s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  s.triangles = {{0, 1, 2}, {0, 3, 4}};
  return s;
}

// Torus with rings x segments quads split into triangles (closed, genus 1, chi = 0).
inline Surface torus(double big_r = 2.0, double small_r = 0.7, int rings = 12,
                     int segments = 8) {
  Surface s;
  for (int i = 0; i < rings; ++i) {
    const double u = 2 * M_PI * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double v = 2 * M_PI * j / segments;
      const double rr = big_r + small_r * std::cos(v);
      s.positions.push_back({rr * std::cos(u), rr * std::sin(u), small_r * std::sin(v)});
    }
  }
  auto id = [&](int i, int j) { return uint32_t((i % rings) * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

// Two disjoint tetrahedra, the second shifted by (5, 0, 0).
inline Surface two_components() {
  Surface a = tetrahedron();
  const uint32_t n = uint32_t(a.positions.size());
  const Surface b = tetrahedron();
  for (const Vec3& p : b.positions) a.positions.push_back(p + Vec3(5, 0, 0));
  for (const Tri& t : b.triangles) a.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return a;
}

// Regular grid of n x n quads on [0, n]^2 (a disk), each split along its diagonal.
inline Surface grid(int n) {
  Surface s;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) s.positions.push_back({double(j), double(i), 0.0});
  auto id = [&](int i, int j) { return uint32_t(i * (n + 1) + j); };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      s.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return s;
}

}  // namespace mc::match::test

namespace mc::match::test {

// uv_sphere with a smooth, asymmetric radial displacement that depends only on the direction:
// two calls with different rings/segments tessellate the same lumpy closed surface.
inline Surface lumpy_sphere(int rings, int segments) {
  Surface s = uv_sphere(1.0, rings, segments);
  for (Vec3& p : s.positions) {
    const Vec3 d = p.normalized();
    const double r = 1.0 + 0.15 * std::sin(3 * d.x() + 1) * std::cos(2 * d.y()) +
                     0.1 * std::sin(4 * d.z() + 0.5 * d.x());
    p = r * d;
  }
  return s;
}

}  // namespace mc::match::test

#include <fstream>
#include <sstream>
#include <string>

namespace mc::match::test {

// A tiny OBJ reader for corpus tests (v and f lines; "f a/b/c" indices; polygons fanned).
// Returns false when the file cannot be opened (tests then skip).
inline bool read_obj(const std::string& path, Surface& s) {
  std::ifstream in(path);
  if (!in) return false;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      s.positions.push_back(p);
    } else if (tag == "f") {
      std::vector<uint32_t> f;
      for (std::string w; ls >> w;) f.push_back(uint32_t(std::stoul(w.substr(0, w.find('/'))) - 1));
      for (size_t k = 2; k < f.size(); ++k) s.triangles.push_back({f[0], f[k - 1], f[k]});
    }
  }
  return true;
}

}  // namespace mc::match::test
