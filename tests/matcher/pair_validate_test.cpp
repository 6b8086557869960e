// Tests of matcher/pair_validate (thesis §4.2, checks 1-4): a nested aligned pair is valid and
// its unnecessary target rim is found; folds, escapes and non-disk patches are rejected.
#include "matcher/pair_validate.h"

#include <gtest/gtest.h>

#include "tests/matcher/pair_fixtures.h"

namespace mc::match {
namespace {

struct Loops {
  std::vector<uint32_t> source, target;
};

Loops loops_of(const test::PairFixture& f) {
  auto s = boundary_loop(f.source);
  auto t = boundary_loop(f.target);
  EXPECT_TRUE(s.ok() && t.ok());
  return {s.ok() ? *s : std::vector<uint32_t>{}, t.ok() ? *t : std::vector<uint32_t>{}};
}

TEST(PairValidate, NestedPairIsValidAndRimIsUnnecessary) {
  auto f = test::nested_grids(8, 12, test::wave, test::wave, 0.3);
  const Loops l = loops_of(f);
  const PairValidation v = validate_pair({&f.source, f.source_uv, l.source},
                                         {&f.target, f.target_uv, l.target}, 1e-9);
  ASSERT_TRUE(v.valid()) << pair_reject_name(v.reject);
  // The target spans [-0.3, 1.3]^2 and the source [0,1]^2: a rim of target triangles is
  // unnecessary, the centre is necessary.
  EXPECT_LT(v.necessary_target_triangles.size(), f.target.triangle_count());
  EXPECT_GT(v.necessary_target_triangles.size(), f.target.triangle_count() / 3);
  const uint32_t centre = uint32_t(2 * (6 * 12 + 6)), corner = 0;
  auto has = [&](uint32_t t) {
    return std::binary_search(v.necessary_target_triangles.begin(),
                              v.necessary_target_triangles.end(), t);
  };
  EXPECT_TRUE(has(centre));
  EXPECT_FALSE(has(corner));
}

TEST(PairValidate, IdenticalPairTouchingTheBoundaryIsValid) {
  auto f = test::nested_grids(6, 6, test::wave, test::wave, 0.0);
  const Loops l = loops_of(f);
  const PairValidation v = validate_pair({&f.target, f.target_uv, l.target},
                                         {&f.target, f.target_uv, l.target}, 1e-9);
  EXPECT_TRUE(v.valid()) << pair_reject_name(v.reject);
  EXPECT_EQ(v.necessary_target_triangles.size(), f.target.triangle_count());
}

TEST(PairValidate, SourceReachingOutsideIsRejected) {
  auto f = test::nested_grids(8, 12, test::wave, test::wave, 0.1);
  const Loops l = loops_of(f);
  std::vector<Vec2> big = f.source_uv;
  for (Vec2& p : big) p *= 1.6;
  const PairValidation v =
      validate_pair({&f.source, big, l.source}, {&f.target, f.target_uv, l.target}, 1e-9);
  EXPECT_EQ(v.reject, PairReject::kSourceOutsideTarget);
  EXPECT_GT(v.outside_points, 0u);
}

TEST(PairValidate, FoldedSourceIsRejected) {
  auto f = test::nested_grids(8, 12, test::wave, test::wave, 0.1);
  const Loops l = loops_of(f);
  std::vector<Vec2> folded = f.source_uv;
  const Tri& t = f.source.triangles[40];
  std::swap(folded[t[1]], folded[t[2]]);
  const PairValidation v =
      validate_pair({&f.source, folded, l.source}, {&f.target, f.target_uv, l.target}, 1e-9);
  EXPECT_EQ(v.reject, PairReject::kSourceSelfIntersects);
  EXPECT_GT(v.source.flipped, 0u);
}

TEST(PairValidate, NonDiskPatchesAreRejected) {
  auto f = test::nested_grids(4, 6, nullptr, nullptr, 0.1);
  const Loops l = loops_of(f);
  const Surface ring = test::annulus(4);
  std::vector<Vec2> ring_uv;
  for (const Vec3& p : ring.positions) ring_uv.push_back(p.head<2>());
  const PairValidation a =
      validate_pair({&f.source, f.source_uv, l.source}, {&ring, ring_uv, l.source}, 1e-9);
  EXPECT_EQ(a.reject, PairReject::kTargetNotDisk);
  const Surface torus = test::punctured_torus();
  const std::vector<Vec2> torus_uv(torus.vertex_count(), Vec2::Zero());
  const PairValidation b =
      validate_pair({&torus, torus_uv, {}}, {&f.target, f.target_uv, l.target}, 1e-9);
  EXPECT_EQ(b.reject, PairReject::kSourceNotDisk);
}

TEST(InsidePolygon, WindingAndTolerance) {
  const std::vector<Vec2> sq = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<uint32_t> loop = {0, 1, 2, 3};
  EXPECT_TRUE(inside_polygon({0.5, 0.5}, sq, loop, 0.0));
  EXPECT_FALSE(inside_polygon({1.5, 0.5}, sq, loop, 0.0));
  EXPECT_TRUE(inside_polygon({1.0 + 1e-12, 0.5}, sq, loop, 1e-9));
  EXPECT_FALSE(inside_polygon({1.0 + 1e-6, 0.5}, sq, loop, 1e-9));
}

}  // namespace
}  // namespace mc::match
