#include "matcher/surface.h"

#include <gtest/gtest.h>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

TEST(Surface, TetrahedronAdjacencyAndNormals) {
  Surface s = test::tetrahedron();
  const Adjacency nb = vertex_neighbours(s);
  for (uint32_t v = 0; v < 4; ++v) EXPECT_EQ(nb.of(v).size(), 3u);
  const Adjacency vt = vertex_triangles(s);
  for (uint32_t v = 0; v < 4; ++v) EXPECT_EQ(vt.of(v).size(), 3u);
  // Outward normals of a centred tetrahedron point away from the centroid.
  const std::vector<Vec3> n = vertex_normals(s);
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : s.positions) centroid += p / 4.0;
  for (uint32_t v = 0; v < 4; ++v) EXPECT_GT(n[v].dot(s.positions[v] - centroid), 0.0);
}

TEST(Surface, AreaOfUnitSquareIsOne) {
  Surface s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}};
  EXPECT_NEAR(s.area(), 1.0, 1e-15);
  EXPECT_NEAR((s.point({0, 0.5, 0.5}) - Vec3(1, 0.5, 0)).norm(), 0.0, 1e-15);
}

TEST(ProjectOnTriangle, InteriorEdgesCornersAndDegenerate) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  TriangleProjection w = project_on_triangle({0.2, 0.3, 5.0}, a, b, c);
  EXPECT_EQ(w.feature, 6);
  EXPECT_NEAR(w.u, 0.2, 1e-15);
  EXPECT_NEAR(w.v, 0.3, 1e-15);
  w = project_on_triangle({0.5, -2.0, 1.0}, a, b, c);  // edge ab
  EXPECT_EQ(w.feature, 3);
  EXPECT_NEAR(w.u, 0.5, 1e-15);
  EXPECT_NEAR(w.v, 0.0, 1e-15);
  w = project_on_triangle({1.0, 1.0, 0.0}, a, b, c);  // edge bc
  EXPECT_EQ(w.feature, 4);
  EXPECT_NEAR((w.point(a, b, c) - Vec3(0.5, 0.5, 0)).norm(), 0.0, 1e-15);
  w = project_on_triangle({-1.0, 0.5, 0.0}, a, b, c);  // edge ca
  EXPECT_EQ(w.feature, 5);
  EXPECT_NEAR(w.v, 0.5, 1e-15);
  w = project_on_triangle({-1.0, 3.0, 0.0}, a, b, c);  // corner c
  EXPECT_EQ(w.feature, 2);
  EXPECT_NEAR(w.v, 1.0, 1e-15);
  w = project_on_triangle({2.0, -1.0, 0.0}, a, b, c);  // corner b
  EXPECT_EQ(w.feature, 1);
  // Collinear corners: the first corner, never NaN.
  w = project_on_triangle({0.3, 0.4, 0.0}, a, b, Vec3(2, 0, 0));
  EXPECT_TRUE(std::isfinite(w.u) && std::isfinite(w.v));
}

}  // namespace
}  // namespace mc::match
