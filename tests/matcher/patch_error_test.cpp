// Tests of matcher/patch_error (thesis §4.3, eqs. 4.19-4.23, Appendix 9.1): the closed form
// equals quadrature, identical patches give 0, a translated patch gives the analytic value
// through a different triangulation, and E_tot does not depend on the direction.
#include "matcher/patch_error.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/matcher/pair_fixtures.h"

namespace mc::match {
namespace {

// ∫ |p(λ) - q(λ)|² dA by collapsed (Duffy) 6x6 Gauss-Legendre: exact far beyond degree 2.
double quadrature(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q, double area) {
  const double x[6] = {-0.9324695142, -0.6612093865, -0.2386191861,
                       0.2386191861,  0.6612093865,  0.9324695142};
  const double w[6] = {0.1713244924, 0.3607615730, 0.4679139346,
                       0.4679139346, 0.3607615730, 0.1713244924};
  double sum = 0.0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double s = 0.5 * (x[i] + 1), t = 0.5 * (x[j] + 1);
      const double l1 = s, l2 = t * (1 - s), l0 = 1 - l1 - l2;
      const Vec3 d = l0 * (p[0] - q[0]) + l1 * (p[1] - q[1]) + l2 * (p[2] - q[2]);
      sum += 0.25 * w[i] * w[j] * (1 - s) * d.squaredNorm();
    }
  return 2.0 * area * sum;  // reference triangle has area 1/2
}

TEST(TrianglePairError, ClosedFormEqualsQuadrature) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    std::array<Vec3, 3> p, q;
    for (size_t k = 0; k < 3; ++k) p[k] = {g(rng), g(rng), g(rng)}, q[k] = {g(rng), g(rng), g(rng)};
    const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    const double exact = triangle_pair_error(p, q, area);
    EXPECT_NEAR(exact, quadrature(p, q, area), 1e-8 * std::max(1.0, exact));
  }
}

TEST(PatchError, IdenticalPatchesGiveZero) {
  auto f = test::nested_grids(8, 8, test::wave, test::wave, 0.0);
  auto e = patch_error(f.target, f.target_uv, f.target, f.target_uv);
  ASSERT_TRUE(e.ok()) << e.status().to_string();
  EXPECT_NEAR(e->e_tot, 0.0, 1e-20);
  EXPECT_NEAR(e->area_source, f.target.area(), 1e-9);
  EXPECT_NEAR(e->source_coverage, 1.0, 1e-9);
}

TEST(PatchError, TranslatedPatchGivesAnalyticValue) {
  auto f = test::nested_grids(8, 8, test::wave, test::wave, 0.0);
  Surface moved = f.target;
  const Vec3 d(0.02, -0.05, 0.1);
  for (Vec3& p : moved.positions) p += d;
  auto e = patch_error(moved, f.target_uv, f.target, f.target_uv);
  ASSERT_TRUE(e.ok());
  const double a = f.target.area();
  EXPECT_NEAR(e->e_source, a * d.squaredNorm(), 1e-12);
  EXPECT_NEAR(e->e_target, a * d.squaredNorm(), 1e-12);
  EXPECT_NEAR(e->e_tot, std::sqrt(2.0) * a * d.squaredNorm(), 1e-12);
  EXPECT_NEAR(e->e_tot_normalized, d.squaredNorm() / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e->e_tot_relative, e->e_tot_normalized / (e->diagonal * e->diagonal), 1e-15);
}

TEST(PatchError, OffsetThroughDifferentTriangulationsIsExact) {
  // Flat source at z = 0 over [0,1]^2, flat target at z = c over [-0.4,1.4]^2; uv = xy for
  // both, so every source point maps to the target point straight above it.
  const double c = 0.3;
  Surface s = test::grid_patch(7), t = test::grid_patch(7, 1.8, [&](double, double) { return c; },
                                                    -0.4, -0.4);
  std::vector<Vec2> su, tu;
  for (const Vec3& p : s.positions) su.push_back(p.head<2>());
  for (const Vec3& p : t.positions) tu.push_back(p.head<2>());
  auto e = patch_error(s, su, t, tu);
  ASSERT_TRUE(e.ok());
  EXPECT_GT(e->pieces, s.triangle_count());
  EXPECT_NEAR(e->area_source, 1.0, 1e-12);
  EXPECT_NEAR(e->area_target, 1.0, 1e-12);
  EXPECT_NEAR(e->e_source, c * c, 1e-12);
  EXPECT_NEAR(e->e_target, c * c, 1e-12);
  // Target triangles outside [0,1]^2 carry no piece: the corner one is unused.
  EXPECT_FALSE(e->target_used[0]);
  EXPECT_TRUE(e->target_used[size_t(2 * (3 * 7 + 3))]);
}

TEST(PatchError, DirectionInvariant) {
  auto f = test::nested_grids(9, 12, test::wave,
                              [](double x, double y) { return test::wave(x, y) + 0.05 * x * y; });
  auto fwd = patch_error(f.source, f.source_uv, f.target, f.target_uv);
  auto bwd = patch_error(f.target, f.target_uv, f.source, f.source_uv);
  ASSERT_TRUE(fwd.ok() && bwd.ok());
  EXPECT_GT(fwd->e_tot, 0.0);
  EXPECT_NEAR(fwd->e_source, bwd->e_target, 1e-12 * fwd->e_tot);
  EXPECT_NEAR(fwd->e_target, bwd->e_source, 1e-12 * fwd->e_tot);
  EXPECT_NEAR(fwd->e_tot, bwd->e_tot, 1e-12 * fwd->e_tot);
  EXPECT_NEAR(fwd->e_tot_normalized, bwd->e_tot_normalized, 1e-12 * fwd->e_tot_normalized);
  EXPECT_NEAR(fwd->source_coverage, 1.0, 1e-9);
}

TEST(PatchError, PrecomputedOverlayGivesTheSameError) {
  // The pair matcher passes validation's merged parametrization instead of a second overlay.
  auto f = test::nested_grids(9, 12, test::wave,
                              [](double x, double y) { return test::wave(x, y) + 0.05 * x * y; });
  const std::vector<OverlayPiece> pieces =
      overlay(f.source_uv, f.source.triangles, f.target_uv, f.target.triangles);
  auto direct = patch_error(f.source, f.source_uv, f.target, f.target_uv);
  auto reused = patch_error(f.source, f.source_uv, f.target, f.target_uv, pieces);
  ASSERT_TRUE(direct.ok() && reused.ok());
  EXPECT_EQ(reused->pieces, direct->pieces);
  EXPECT_EQ(reused->e_source, direct->e_source);
  EXPECT_EQ(reused->e_target, direct->e_target);
  EXPECT_EQ(reused->e_tot_relative, direct->e_tot_relative);
  // A piece naming a triangle the target lacks is refused, not read out of bounds.
  std::vector<OverlayPiece> bad = pieces;
  bad.back().target_triangle = uint32_t(f.target.triangle_count());
  EXPECT_EQ(patch_error(f.source, f.source_uv, f.target, f.target_uv, bad).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(PatchError, RejectsMismatchedInput) {
  auto f = test::nested_grids(3, 4, nullptr, nullptr);
  std::vector<Vec2> short_uv(f.source_uv.begin(), f.source_uv.end() - 1);
  EXPECT_EQ(patch_error(f.source, short_uv, f.target, f.target_uv).status().code(),
            StatusCode::kInvalidArgument);
  Surface bad = f.target;
  bad.triangles[1][0] = 12345;
  EXPECT_FALSE(patch_error(f.source, f.source_uv, bad, f.target_uv).ok());
}

}  // namespace
}  // namespace mc::match
