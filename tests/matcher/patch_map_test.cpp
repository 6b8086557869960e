// Tests of matcher/patch_map (thesis §4.2): map ∘ inverse is the identity, sampled points
// have exactly one preimage, points outside the other patch have none.
#include "matcher/patch_map.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/matcher/pair_fixtures.h"

namespace mc::match {
namespace {

SurfacePoint random_point(std::mt19937& rng, size_t triangles) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double a = u01(rng), b = u01(rng);
  if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
  return {uint32_t(std::uniform_int_distribution<size_t>(0, triangles - 1)(rng)), a, b};
}

// Number of triangles strictly containing p (barycentrics > eps).
int strict_cover(const std::vector<Vec2>& uv, const std::vector<Tri>& tris, const Vec2& p) {
  int n = 0;
  for (const Tri& t : tris)
    if (planar_barycentrics(p, uv[t[0]], uv[t[1]], uv[t[2]]).minCoeff() > 1e-9) ++n;
  return n;
}

TEST(PatchMap, MapThenInverseIsIdentity) {
  auto f = test::nested_grids(9, 13, test::wave, test::wave);
  auto m = PatchMap::create(f.source_uv, f.source.triangles, f.target_uv, f.target.triangles);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  std::mt19937 rng(7);
  for (int i = 0; i < 2000; ++i) {
    const SurfacePoint p = random_point(rng, f.source.triangle_count());
    const auto q = m->to_target(p);
    ASSERT_TRUE(q.has_value());
    const auto back = m->to_source(*q);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR((m->source_uv(*back) - m->source_uv(p)).norm(), 0.0, 1e-9);
    EXPECT_NEAR((f.source.point(*back) - f.source.point(p)).norm(), 0.0, 1e-9);
  }
}

TEST(PatchMap, SampledTargetPointsHaveAtMostOnePreimage) {
  auto f = test::nested_grids(8, 12, test::wave, test::wave);
  auto m = PatchMap::create(f.source_uv, f.source.triangles, f.target_uv, f.target.triangles);
  ASSERT_TRUE(m.ok());
  std::mt19937 rng(11);
  int mapped = 0;
  for (int i = 0; i < 1500; ++i) {
    const SurfacePoint q = random_point(rng, f.target.triangle_count());
    const Vec2 uv = m->target_uv(q);
    const int cover = strict_cover(f.source_uv, f.source.triangles, uv);
    EXPECT_LE(cover, 1);
    const auto p = m->to_source(q);
    if (cover == 1) {
      ASSERT_TRUE(p.has_value());
      EXPECT_NEAR((m->source_uv(*p) - uv).norm(), 0.0, 1e-9);
      ++mapped;
    }
  }
  EXPECT_GT(mapped, 500);  // the source covers about 70% of the target
}

TEST(PatchMap, TargetRimOutsideSourceHasNoPreimage) {
  auto f = test::nested_grids(6, 12, test::wave, test::wave, 0.3);
  auto m = PatchMap::create(f.source_uv, f.source.triangles, f.target_uv, f.target.triangles);
  ASSERT_TRUE(m.ok());
  // Target triangle 0 sits in the corner (-0.3, -0.3): outside the source's [0,1]^2.
  EXPECT_FALSE(m->to_source({0, 1.0 / 3, 1.0 / 3}).has_value());
  EXPECT_FALSE(m->to_target({uint32_t(f.source.triangle_count()), 0.2, 0.2}).has_value());
}

TEST(PatchMap, RejectsBadInput) {
  auto f = test::nested_grids(3, 4, nullptr, nullptr);
  std::vector<Tri> bad = f.source.triangles;
  bad[0][2] = 1000;
  EXPECT_EQ(PatchMap::create(f.source_uv, bad, f.target_uv, f.target.triangles).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(PatchMap::create(f.source_uv, {}, f.target_uv, f.target.triangles).ok());
}

TEST(TriangleGrid, CandidatesCoverEveryOverlappingTriangle) {
  const Surface s = test::grid_patch(10);
  std::vector<Vec2> uv;
  for (const Vec3& p : s.positions) uv.push_back(p.head<2>());
  const TriangleGrid grid(uv, s.triangles);
  std::vector<uint32_t> c;
  grid.candidates({0.31, 0.31}, {0.49, 0.38}, c);
  // Cells (3,3) and (4,3): four triangles fully inside the box's span must be listed.
  for (uint32_t t : {uint32_t(2 * (3 * 10 + 3)), uint32_t(2 * (3 * 10 + 4) + 1)})
    EXPECT_NE(std::find(c.begin(), c.end(), t), c.end());
  EXPECT_LT(c.size(), s.triangle_count() / 4);
}

}  // namespace
}  // namespace mc::match
