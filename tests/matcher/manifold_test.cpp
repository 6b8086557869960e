// Tests of matcher/manifold: the §2.2 / §4.1 criteria counted on tiny synthetic meshes.
#include "matcher/manifold.h"

#include <gtest/gtest.h>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

ManifoldReport check(const Surface& s) { return check_manifold(s.triangles, s.vertex_count()); }

TEST(Manifold, TetrahedronIsClosedGenusZero) {
  const ManifoldReport r = check(test::tetrahedron());
  EXPECT_TRUE(r.is_closed_manifold());
  EXPECT_FALSE(r.is_disk());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.euler_characteristic, 2);
  EXPECT_EQ(r.genus(), 0);
  EXPECT_EQ(r.boundary_loops, 0u);
}

TEST(Manifold, OpenConeIsADisk) {
  const ManifoldReport r = check(test::open_cone(8));
  EXPECT_TRUE(r.is_manifold());
  EXPECT_FALSE(r.is_closed_manifold());
  EXPECT_TRUE(r.is_disk());
  EXPECT_EQ(r.boundary_edges, 8u);
  EXPECT_EQ(r.boundary_loops, 1u);
}

TEST(Manifold, EdgeInThreeTrianglesIsNonmanifold) {
  const ManifoldReport r = check(test::non_manifold_edge());
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_FALSE(r.is_manifold());
  const ManifoldFlags f = manifold_flags(test::non_manifold_edge().triangles, 5);
  for (int t = 0; t < 3; ++t) EXPECT_EQ(f.triangle_on_nonmanifold_edge[t], 1) << t;
}

TEST(Manifold, BowTieVertexIsNonmanifold) {
  const Surface s = test::non_manifold_vertex();
  const ManifoldReport r = check(s);
  EXPECT_EQ(r.nonmanifold_vertices, 1u);
  EXPECT_EQ(r.isolated_triangles, 2u);
  EXPECT_EQ(r.components, 1u);  // components are vertex-connected
  EXPECT_FALSE(r.is_manifold());
  const ManifoldFlags f = manifold_flags(s.triangles, s.vertex_count());
  EXPECT_EQ(f.vertex_nonmanifold[0], 1);
  for (uint32_t v = 1; v < 5; ++v) EXPECT_EQ(f.vertex_nonmanifold[v], 0) << v;
}

TEST(Manifold, TorusIsClosedGenusOne) {
  const ManifoldReport r = check(test::torus());
  EXPECT_TRUE(r.is_closed_manifold());
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_EQ(r.genus(), 1);
}

TEST(Manifold, FlippedTriangleGivesInconsistentEdges) {
  Surface s = test::tetrahedron();
  std::swap(s.triangles[0][1], s.triangles[0][2]);
  const ManifoldReport r = check(s);
  EXPECT_EQ(r.inconsistent_edges, 3u);
  EXPECT_FALSE(r.is_manifold());
  EXPECT_EQ(r.boundary_edges, 0u);
}

TEST(Manifold, GridWithHoleHasTwoLoops) {
  Surface s = test::grid(4);
  EXPECT_TRUE(check(s).is_disk());
  // Remove the two triangles of the quad at (1, 1): an inner hole.
  const size_t quad = 1 * 4 + 1;
  s.triangles.erase(s.triangles.begin() + long(2 * quad), s.triangles.begin() + long(2 * quad + 2));
  const ManifoldReport r = check(s);
  EXPECT_TRUE(r.is_manifold());
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_FALSE(r.is_disk());
}

TEST(Manifold, TwoComponentsCountedAndLabelled) {
  const Surface s = test::two_components();
  EXPECT_EQ(check(s).components, 2u);
  std::vector<uint32_t> label(s.triangle_count(), 0);
  for (size_t t = 4; t < 8; ++t) label[t] = 1;
  const auto reports = check_manifold_per_label(s.triangles, s.vertex_count(), label, 2);
  ASSERT_EQ(reports.size(), 2u);
  for (const ManifoldReport& r : reports) {
    EXPECT_TRUE(r.is_closed_manifold());
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.triangles, 4u);
    EXPECT_EQ(r.euler_characteristic, 2);
  }
}

TEST(Manifold, BadTrianglesAreSkippedNotFatal) {
  Surface s = test::tetrahedron();
  s.triangles.push_back({0, 0, 1});
  s.triangles.push_back({0, 1, 99});
  const ManifoldReport r = check(s);
  EXPECT_EQ(r.skipped_triangles, 2u);
  EXPECT_TRUE(r.is_closed_manifold());
  // Labels past label_count and missing labels skip their triangles.
  const std::vector<uint32_t> label = {0, 7};
  const auto reports = check_manifold_per_label(s.triangles, s.vertex_count(), label, 1);
  EXPECT_EQ(reports[0].triangles, 1u);
}

TEST(Manifold, EmptyInput) {
  const ManifoldReport r = check_manifold({}, 0);
  EXPECT_EQ(r.components, 0u);
  EXPECT_EQ(r.triangles, 0u);
  EXPECT_FALSE(r.is_disk());
}

}  // namespace
}  // namespace mc::match
