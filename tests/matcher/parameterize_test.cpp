// Tests of matcher/parameterize (thesis §4.2): every method gives an injective, normalised
// flattening of disk patches; non-disk patches are rejected with a reason.
#include "matcher/parameterize.h"

#include <gtest/gtest.h>

#include "tests/matcher/disk_meshes.h"

namespace mc::match {
namespace {

double uv_area(const Surface& s, const std::vector<Vec2>& uv) {
  double a = 0.0;
  for (const Tri& t : s.triangles) a += signed_area(uv[t[0]], uv[t[1]], uv[t[2]]);
  return a;
}

void expect_good(const Surface& s, ParamMethod m) {
  SCOPED_TRACE(std::string(param_method_name(m)));
  auto p = parameterize(s, {m, m});  // no fallback: the method itself must succeed
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_EQ(p->method, m);
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  ASSERT_EQ(p->uv.size(), s.vertex_count());
  EXPECT_TRUE(check_injective(p->uv, s.triangles, p->boundary).injective());
  for (const Tri& t : s.triangles) EXPECT_GT(signed_area(p->uv[t[0]], p->uv[t[1]], p->uv[t[2]]), 0.0);
  EXPECT_NEAR(uv_area(s, p->uv), s.area(), 1e-9 * s.area());
  const Distortion d = param_distortion(s, p->uv);
  EXPECT_GE(d.angle, 1.0 - 1e-12);
  EXPECT_GE(d.area, 1.0 - 1e-12);
}

TEST(Parameterize, BoundaryLoopOfGridIsCounterClockwise) {
  const Surface s = test::grid_patch(5);
  auto loop = boundary_loop(s);
  ASSERT_TRUE(loop.ok());
  EXPECT_EQ(loop->size(), 20u);
  double a = 0.0;  // shoelace of the xy outline
  for (size_t i = 0; i < loop->size(); ++i) {
    const Vec3& p = s.positions[(*loop)[i]];
    const Vec3& q = s.positions[(*loop)[(i + 1) % loop->size()]];
    a += 0.5 * (p.x() * q.y() - q.x() * p.y());
  }
  EXPECT_NEAR(a, 1.0, 1e-12);
}

TEST(Parameterize, EveryMethodIsInjectiveOnWavyGrid) {
  const Surface s = test::grid_patch(12, 1.0, test::wave);
  for (ParamMethod m : kAllParamMethods) expect_good(s, m);
}

TEST(Parameterize, FixedBorderMethodsAreInjectiveOnSphericalCap) {
  const Surface s = test::spherical_cap(1.0, 1.2, 8, 24);
  for (ParamMethod m : kAllParamMethods) {
    if (m == ParamMethod::kCgalLscm || m == ParamMethod::kCgalArap) continue;  // free border
    expect_good(s, m);
  }
}

TEST(Parameterize, FlatGridIsNearlyIsometricWithMeanValue) {
  // A square flattened onto a disk keeps angles within a bounded factor.
  const Surface s = test::grid_patch(10);
  auto p = parameterize(s, {ParamMethod::kMeanValue});
  ASSERT_TRUE(p.ok());
  const Distortion d = param_distortion(s, p->uv);
  EXPECT_LT(d.angle, 1.5);
  EXPECT_LT(d.area, 1.5);
}

TEST(Parameterize, FallsBackWhenTheMethodFolds) {
  // LSCM with a free border folds on a strongly curved cap; the fallback then takes over.
  const Surface s = test::spherical_cap(1.0, 2.6, 10, 24);
  auto lscm = parameterize(s, {ParamMethod::kCgalLscm, ParamMethod::kCgalLscm});
  auto p = parameterize(s, {ParamMethod::kCgalLscm, ParamMethod::kMeanValue});
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  if (!lscm.ok()) {
    EXPECT_EQ(p->method, ParamMethod::kMeanValue);
  }
  EXPECT_TRUE(check_injective(p->uv, s.triangles, p->boundary).injective());
}

TEST(Parameterize, RejectsNonManifoldFan) {
  auto p = parameterize(test::bowtie());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kBadInput);
  EXPECT_NE(p.status().message().find("vertex twice"), std::string::npos) << p.status().message();
}

TEST(Parameterize, RejectsExtraBoundaryLoop) {
  auto p = parameterize(test::annulus());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kBadInput);
  EXPECT_NE(p.status().message().find("boundary loops"), std::string::npos) << p.status().message();
}

TEST(Parameterize, RejectsGenusOne) {
  auto p = parameterize(test::punctured_torus());
  ASSERT_FALSE(p.ok());
  EXPECT_EQ(p.status().code(), StatusCode::kBadInput);
  EXPECT_NE(p.status().message().find("Euler characteristic -1"), std::string::npos)
      << p.status().message();
}

TEST(Parameterize, RejectsClosedSurfaceAndBadIndices) {
  Surface closed;
  closed.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  closed.triangles = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  EXPECT_EQ(parameterize(closed).status().code(), StatusCode::kBadInput);
  Surface bad = test::grid_patch(2);
  bad.triangles[0][1] = 999;
  EXPECT_FALSE(parameterize(bad).ok());
}

TEST(CheckInjective, DetectsFlipAndBoundaryCrossing) {
  Surface s = test::grid_patch(3);
  auto p = parameterize(s);
  ASSERT_TRUE(p.ok());
  std::vector<Vec2> uv = p->uv;
  std::swap(uv[s.triangles[4][1]], uv[s.triangles[4][2]]);  // fold one interior region
  EXPECT_GT(check_injective(uv, s.triangles, p->boundary).flipped, 0u);
  uv = p->uv;
  uv[p->boundary[0]] = uv[p->boundary[6]] * 3.0;  // drag a boundary vertex across the border
  EXPECT_FALSE(check_injective(uv, s.triangles, p->boundary).injective());
}

}  // namespace
}  // namespace mc::match
