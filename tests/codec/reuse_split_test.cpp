// Tests of codec/reuse_split.h: a split puts its vertex at the centroid or edge middle moved
// along the normal by its offset, keeps the region closed and consistently oriented where it
// was and its boundary where it had one, refuses what a corrupt stream names (the boundary, an
// edge of three triangles, a triangle out of range), and its coding gives back every split.
#include "codec/reuse_split.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

// The directed edges used by exactly one triangle with no twin: the boundary.
std::set<std::pair<uint32_t, uint32_t>> boundary_of(const Mesh& m) {
  std::multiset<std::pair<uint32_t, uint32_t>> directed;
  for (const Triangle& t : m.triangles)
    for (int k = 0; k < 3; ++k) directed.insert({t[size_t(k)], t[size_t((k + 1) % 3)]});
  std::set<std::pair<uint32_t, uint32_t>> out;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) out.insert({a, b});
  return out;
}

double area(const Mesh& m) {
  double sum = 0;
  for (const Triangle& t : m.triangles) {
    const Vec3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
                 z = u[0] * v[1] - u[1] * v[0];
    sum += 0.5 * std::sqrt(x * x + y * y + z * z);
  }
  return sum;
}

// A flat 2 x 2 grid of quads in the z = 0 plane, facing +z.
Mesh flat_grid() {
  Mesh m;
  for (int y = 0; y <= 2; ++y)
    for (int x = 0; x <= 2; ++x) m.positions.push_back({float(x), float(y), 0.0f});
  m.triangles = test::quad_grid(2, 2);
  return m;
}

TEST(ReuseSplit, AnEdgeSplitPutsItsVertexAboveTheEdgeMiddleAndKeepsTheBoundary) {
  Mesh m = flat_grid();
  const auto boundary = boundary_of(m);
  // Triangle 0 is (0, 1, 4): its edge from corner 2 to corner 0 (4 -> 0) is the diagonal of
  // the first quad, which triangle 1 (0, 4, 3) has the other way.
  ReuseRefiner refiner(m);
  ASSERT_TRUE(refiner.apply({0, 3, 4}, 0.25).ok());
  ASSERT_EQ(m.vertex_count(), 10u);
  ASSERT_EQ(m.triangle_count(), 10u);
  const Vec3f v = m.positions[9];
  EXPECT_FLOAT_EQ(v[0], 0.5f);
  EXPECT_FLOAT_EQ(v[1], 0.5f);
  EXPECT_FLOAT_EQ(v[2], 1.0f);  // 4 steps of 0.25 along +z
  EXPECT_EQ(boundary_of(m), boundary);
  // The four triangles at the new vertex all use it, and nothing uses the old diagonal.
  int at_v = 0;
  for (const Triangle& t : m.triangles) {
    at_v += std::count(t.begin(), t.end(), 9u) > 0;
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      EXPECT_FALSE((a == 0 && b == 4) || (a == 4 && b == 0));
    }
  }
  EXPECT_EQ(at_v, 4);
  // Flat with offset 0: the area is the grid's.
  Mesh flat = flat_grid();
  ASSERT_TRUE(apply_reuse_splits(flat, std::vector<ReuseSplit>{{0, 3, 0}}, 0.25, 100, {}).ok());
  EXPECT_NEAR(area(flat), 4.0, 1e-6);
}

TEST(ReuseSplit, ACentroidSplitMakesThreeTrianglesAroundTheMovedCentroid) {
  Mesh m = flat_grid();
  ASSERT_TRUE(apply_reuse_splits(m, std::vector<ReuseSplit>{{0, 0, -2}}, 0.5, 100, {}).ok());
  ASSERT_EQ(m.triangle_count(), 10u);
  const Vec3f v = m.positions[9];
  EXPECT_FLOAT_EQ(v[0], 2.0f / 3.0f);  // (0 + 1 + 1) / 3
  EXPECT_FLOAT_EQ(v[1], 1.0f / 3.0f);  // (0 + 0 + 1) / 3
  EXPECT_FLOAT_EQ(v[2], -1.0f);
  EXPECT_EQ(boundary_of(m), boundary_of(flat_grid()));
  // A boundary triangle may be split at its centroid: its boundary edge stays.
  Mesh n = flat_grid();
  ASSERT_TRUE(apply_reuse_splits(n, std::vector<ReuseSplit>{{1, 0, 0}}, 1.0, 100, {}).ok());
  EXPECT_EQ(boundary_of(n), boundary_of(flat_grid()));
  EXPECT_NEAR(area(n), 4.0, 1e-6);
}

TEST(ReuseSplit, RefusesTheBoundaryASharedEdgeAndWhatIsOutOfRange) {
  Mesh m = flat_grid();
  ReuseRefiner refiner(m);
  // (0, 1, 4): 0 -> 1 is on the grid's border.
  EXPECT_EQ(refiner.apply({0, 1, 0}, 1.0).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(refiner.apply({8, 1, 0}, 1.0).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(refiner.apply({0, 4, 0}, 1.0).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(m.vertex_count(), 9u);
  EXPECT_EQ(m.triangle_count(), 8u);
  // A third triangle on the edge 0 - 4 makes it shared both ways.
  Mesh fan = flat_grid();
  fan.positions.push_back({0.5f, 0.5f, 1.0f});
  fan.triangles.push_back({4, 0, 9});
  EXPECT_EQ(apply_reuse_splits(fan, std::vector<ReuseSplit>{{0, 3, 0}}, 1.0, 100, {}).code(),
            StatusCode::kCorruptStream);
  // A degenerate triangle's repeated corner is no edge.
  Mesh degenerate = flat_grid();
  degenerate.triangles[0] = {0, 0, 4};
  EXPECT_EQ(apply_reuse_splits(degenerate, std::vector<ReuseSplit>{{0, 1, 0}}, 1.0, 100, {}).code(),
            StatusCode::kCorruptStream);
  // An offset that leaves the float range.
  Mesh far = flat_grid();
  EXPECT_EQ(
      apply_reuse_splits(far, std::vector<ReuseSplit>{{0, 0, INT32_MAX}}, 1e300, 100, {}).code(),
      StatusCode::kCorruptStream);
  // Counts are checked before anything grows.
  Mesh big = flat_grid();
  EXPECT_EQ(apply_reuse_splits(big, std::vector<ReuseSplit>(5, ReuseSplit{}), 1.0, 17, {}).code(),
            StatusCode::kLimitExceeded);
  EXPECT_EQ(big.triangle_count(), 8u);
}

// An edge between two boundary vertices (a chord) is not split: the fill rule reads the
// region's edges between boundary vertices, which splits must leave as they are.
TEST(ReuseSplit, RefusesAChordBetweenTwoBoundaryVertices) {
  Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  quad.triangles = test::quad_grid(1, 1);  // (0, 1, 3), (0, 3, 2): the diagonal 0-3 inside
  const std::vector<uint64_t> boundary = {uint64_t(0) << 32 | 1, uint64_t(1) << 32 | 3,
                                          uint64_t(3) << 32 | 2, uint64_t(2) << 32 | 0};
  Mesh refused = quad;
  EXPECT_EQ(
      apply_reuse_splits(refused, std::vector<ReuseSplit>{{0, 3, 0}}, 1.0, 100, boundary).code(),
      StatusCode::kCorruptStream);
  Mesh split = quad;  // without the boundary given, the same split is made
  EXPECT_TRUE(apply_reuse_splits(split, std::vector<ReuseSplit>{{0, 3, 0}}, 1.0, 100, {}).ok());
  // The centroid of a boundary triangle may still be split.
  EXPECT_TRUE(
      apply_reuse_splits(refused, std::vector<ReuseSplit>{{0, 0, 0}}, 1.0, 100, boundary).ok());
}

TEST(ReuseSplit, ManySplitsOfSplitTrianglesKeepAClosedSurfaceClosed) {
  Mesh m = test::uv_sphere(1.0f, 6, 8);
  ASSERT_TRUE(test::every_edge_twice(m));
  std::mt19937 rng(7);
  ReuseRefiner refiner(m);
  int edge_splits = 0;
  for (int i = 0; i < 400; ++i) {
    const uint32_t t = uint32_t(rng() % m.triangle_count());
    const uint8_t kind = uint8_t(rng() % kSplitKinds);
    const int32_t offset = int32_t(rng() % 5) - 2;
    ASSERT_TRUE(refiner.apply({t, kind, offset}, 0.01).ok()) << i;
    edge_splits += kind != 0;
  }
  EXPECT_GT(edge_splits, 250);
  EXPECT_EQ(m.vertex_count(), 6u * 8u - 8u + 2u + 400u);
  EXPECT_TRUE(test::every_edge_twice(m));
  EXPECT_TRUE(boundary_of(m).empty());
}

TEST(ReuseSplit, CodingGivesBackEverySplitAndRefusesWhatIsLeftOrMissing) {
  std::mt19937 rng(3);
  std::vector<ReuseSplit> splits;
  for (int i = 0; i < 300; ++i)
    splits.push_back(
        {uint32_t(rng() % 5000), uint8_t(rng() % kSplitKinds), int32_t(rng() % 21) - 10});
  splits.push_back({UINT32_MAX, 3, INT32_MIN});
  splits.push_back({0, 0, INT32_MAX});
  const std::vector<uint8_t> bytes = encode_reuse_splits(splits);
  auto back = decode_reuse_splits(bytes, uint32_t(splits.size()));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(*back, splits);
  EXPECT_TRUE(encode_reuse_splits({}).empty());
  // Asking for more splits than were coded reads past the end; fewer leaves bytes unread.
  EXPECT_FALSE(decode_reuse_splits(bytes, uint32_t(splits.size() + 40)).ok());
  EXPECT_FALSE(decode_reuse_splits(bytes, uint32_t(splits.size() / 2)).ok());
  std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + bytes.size() / 2);
  EXPECT_FALSE(decode_reuse_splits(cut, uint32_t(splits.size())).ok());
}

}  // namespace
}  // namespace mc
