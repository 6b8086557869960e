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

}  // namespace
}  // namespace mc::match
