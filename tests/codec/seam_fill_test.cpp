// The fill rule (codec/seam_fill.h, spec/FORMAT.md "Fill rule"): what a format 1.4 decoder
// derives to close the gaps between the reused region and the remainder.
#include "codec/seam_fill.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

Mesh without(const Mesh& m, const std::vector<size_t>& drop) {
  Mesh out;
  out.positions = m.positions;
  for (size_t f = 0; f < m.triangle_count(); ++f)
    if (std::find(drop.begin(), drop.end(), f) == drop.end())
      out.triangles.push_back(m.triangles[f]);
  return out;
}

TEST(SeamFill, ClosesTheHolesOfAReusedRegion) {
  const Mesh sphere = test::uv_sphere(1.0f, 8, 12);
  // Two single-triangle holes and one of two adjacent triangles (a quadrilateral).
  const std::vector<size_t> drop{3, 40, 41, 70};
  const Mesh region = without(sphere, drop);
  ASSERT_FALSE(test::every_edge_twice(region));
  const SeamFill fill = fill_seam_gaps(region, {});
  ASSERT_TRUE(fill.status.ok()) << fill.status.to_string();
  EXPECT_EQ(fill.triangles.size(), drop.size());
  Mesh closed = region;
  closed.triangles.insert(closed.triangles.end(), fill.triangles.begin(), fill.triangles.end());
  EXPECT_TRUE(test::every_edge_twice(closed));
}

TEST(SeamFill, RemainderEdgesBorderTheGap) {
  const Mesh sphere = test::uv_sphere(1.0f, 8, 12);
  // Triangles 40 and 41 share an edge; 41 is coded in the remainder, so only 40 is a gap.
  const Mesh region = without(sphere, {40, 41});
  const std::vector<ReusedEdge> remainder =
      edges_between_reused(std::span(&sphere.triangles[41], 1), uint32_t(sphere.vertex_count()));
  EXPECT_EQ(remainder.size(), 3u);
  const SeamFill fill = fill_seam_gaps(region, remainder);
  ASSERT_TRUE(fill.status.ok()) << fill.status.to_string();
  ASSERT_EQ(fill.triangles.size(), 1u);
  Triangle got = fill.triangles[0], want = sphere.triangles[40];
  std::rotate(got.begin(), std::min_element(got.begin(), got.end()), got.end());
  std::rotate(want.begin(), std::min_element(want.begin(), want.end()), want.end());
  EXPECT_EQ(got, want);
  // Remainder edges to new vertices (at or past the reused count) are not the fill's business.
  EXPECT_TRUE(edges_between_reused(std::span(&sphere.triangles[41], 1), 0).empty());
}

// An annulus in the plane z = 0 between two circles of `n` vertices: two gap polygons of n
// corners each (the disc inside, the plane outside), whose clipping scans about n^2 corners.
Mesh annulus(int n) {
  Mesh m;
  for (int ring = 0; ring < 2; ++ring)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n, r = ring == 0 ? 2.0 : 1.0;
      m.positions.push_back({float(r * std::cos(a)), float(r * std::sin(a)), 0.0f});
    }
  const uint32_t un = uint32_t(n);
  for (uint32_t i = 0; i < un; ++i) {
    const uint32_t j = (i + 1) % un;
    m.triangles.push_back({i, j, un + i});
    m.triangles.push_back({un + i, j, un + j});
  }
  return m;
}

TEST(SeamFill, FillsLargePolygonsWithinTheWorkBound) {
  const Mesh ring = annulus(200);
  const SeamFill fill = fill_seam_gaps(ring, {});
  ASSERT_TRUE(fill.status.ok()) << fill.status.to_string();
  EXPECT_EQ(fill.triangles.size(), 2u * (200 - 2));
  Mesh closed = ring;
  closed.triangles.insert(closed.triangles.end(), fill.triangles.begin(), fill.triangles.end());
  EXPECT_TRUE(test::every_edge_twice(closed));
}

TEST(SeamFill, HugePolygonStopsAtTheWorkBound) {
  // 2 x 1500^2 / 2 corners scanned against a bound of 2^20 + 64 x 3000.
  const SeamFill fill = fill_seam_gaps(annulus(1500), {});
  EXPECT_EQ(fill.status.code(), StatusCode::kLimitExceeded) << fill.status.to_string();
}

TEST(SeamFill, GapThatDoesNotCloseIsCorrupt) {
  // One reused triangle (0, 1, 2) and a remainder edge 0 -> 3 that nothing closes.
  Mesh region;
  region.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  region.triangles = {{0, 1, 2}};
  const SeamFill closed = fill_seam_gaps(region, {});
  ASSERT_TRUE(closed.status.ok());
  ASSERT_EQ(closed.triangles.size(), 1u);  // the triangle's back
  EXPECT_EQ(closed.triangles[0], (Triangle{0, 2, 1}));
  const std::vector<ReusedEdge> dangling{{0, 3}};
  const SeamFill open = fill_seam_gaps(region, dangling);
  EXPECT_EQ(open.status.code(), StatusCode::kCorruptStream) << open.status.to_string();
  EXPECT_FALSE(open.trouble.empty());
  // Out-of-range corners in a hostile stream are ignored, not read.
  const std::vector<ReusedEdge> wild{{0, 4000000000u}, {7, 7}};
  EXPECT_TRUE(fill_seam_gaps(region, wild).status.ok());
}

}  // namespace
}  // namespace mc
