// Tests of matcher/curvature (thesis eqs. 3.18-3.22): the quadric fit recovers the Gaussian
// curvature of spheres, planes, cylinders and saddles, and the unit convention makes it
// scale-free.
#include "matcher/curvature.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

// Height field z = f(x, y) over an n x n grid of [-1, 1]², two triangles per cell.
template <typename F>
Surface height_field(int n, F f) {
  Surface s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = -1.0 + 2.0 * i / n, y = -1.0 + 2.0 * j / n;
      s.positions.push_back({x, y, f(x, y)});
    }
  auto id = [n](int i, int j) { return uint32_t(i + (n + 1) * j); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

uint32_t centre_vertex(int n) { return uint32_t(n / 2 + (n + 1) * (n / 2)); }

TEST(Curvature, SphereHasOneOverRSquared) {
  const double r = 2.0;
  const Surface s = test::uv_sphere(r, 32, 64);
  const CurvatureContext ctx = make_curvature_context(s);
  for (uint32_t v : {40u, 300u, 700u, 1000u}) {
    const auto k = gaussian_curvature(ctx, v);
    ASSERT_TRUE(k.has_value());
    EXPECT_NEAR(*k, 1.0 / (r * r), 0.03 / (r * r)) << v;
  }
}

TEST(Curvature, UnitMakesItScaleFree) {
  // The same sphere in millimetres and in metres gives the same K when K is expressed
  // against a length that scales with the mesh.
  Surface small = test::uv_sphere(0.001, 24, 48), big = test::uv_sphere(1000.0, 24, 48);
  const auto ks = gaussian_curvature(make_curvature_context(small), 100, {.length_unit = 0.002});
  const auto kb = gaussian_curvature(make_curvature_context(big), 100, {.length_unit = 2000.0});
  ASSERT_TRUE(ks && kb);
  EXPECT_NEAR(*ks, 4.0, 0.25);  // (diameter / r)² = 4, coarse tessellation
  EXPECT_NEAR(*ks, *kb, 1e-6 * *kb);
}

TEST(Curvature, PlaneAndCylinderAreFlatSaddleIsNegative) {
  const int n = 20;
  const auto plane = height_field(n, [](double x, double y) { return 0.3 * x - 0.2 * y; });
  const auto kp = gaussian_curvature(make_curvature_context(plane), centre_vertex(n));
  ASSERT_TRUE(kp.has_value());
  EXPECT_NEAR(*kp, 0.0, 1e-9);
  const auto cylinder = height_field(n, [](double x, double) { return std::sqrt(4.0 - x * x); });
  const auto kc = gaussian_curvature(make_curvature_context(cylinder), centre_vertex(n));
  ASSERT_TRUE(kc.has_value());
  EXPECT_NEAR(*kc, 0.0, 1e-3);
  // z = x² - y²: K(0) = (2·2·(-1)·... ) = 4ac - b² = -4 with a = 1, c = -1.
  const auto saddle = height_field(n, [](double x, double y) { return x * x - y * y; });
  const CurvatureContext sc = make_curvature_context(saddle);
  const auto ks = gaussian_curvature(sc, centre_vertex(n));
  ASSERT_TRUE(ks.has_value());
  EXPECT_NEAR(*ks, -4.0, 0.05);
}

TEST(Curvature, SurfacePointBlendsCorners) {
  const Surface s = test::uv_sphere(1.0, 24, 48);
  const CurvatureContext ctx = make_curvature_context(s);
  std::vector<double> cache;
  const auto k = gaussian_curvature_at(ctx, {200, 0.3, 0.3}, {}, cache);
  ASSERT_TRUE(k.has_value());
  EXPECT_NEAR(*k, 1.0, 0.05);
  EXPECT_EQ(cache.size(), s.vertex_count());
  EXPECT_FALSE(gaussian_curvature_at(ctx, {uint32_t(s.triangle_count()), 0, 0}, {}, cache));
}

TEST(Curvature, TooFewNeighboursGiveNoValue) {
  Surface s = test::tetrahedron();  // 4 vertices: fewer than the 6 points of eq. 3.21
  s.positions.push_back({5, 5, 5});  // isolated vertex, no normal
  const CurvatureContext ctx = make_curvature_context(s);
  EXPECT_FALSE(gaussian_curvature(ctx, 0).has_value());
  EXPECT_FALSE(gaussian_curvature(ctx, 4).has_value());
  EXPECT_FALSE(gaussian_curvature(ctx, 99).has_value());
}

}  // namespace
}  // namespace mc::match
