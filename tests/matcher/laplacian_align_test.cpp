// Tests of matcher/laplacian_align (thesis §4.2, eqs. 4.3-4.13): anchors land on their
// targets, a similarity of the boundary moves the whole parametrization by that similarity
// (the 2D T_i is exact), non-rigid boundary moves keep the triangulation unfolded.
#include "matcher/laplacian_align.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/matcher/disk_meshes.h"

namespace mc::match {
namespace {

struct Flat {
  Surface s;
  Parametrization p;
};

Flat flat_wave(int n) {
  Flat f{test::grid_patch(n, 1.0, test::wave), {}};
  auto p = parameterize(f.s);
  EXPECT_TRUE(p.ok());
  f.p = std::move(p).value();
  return f;
}

TEST(LaplacianAlign, SimilarityOfAnchorsMovesEverythingBySimilarity) {
  const Flat f = flat_wave(10);
  const double th = 0.7, scale = 1.6;
  const Eigen::Matrix2d r = scale * Eigen::Rotation2Dd(th).toRotationMatrix();
  const Vec2 t(0.3, -2.0);
  std::vector<Vec2> targets;
  for (uint32_t v : f.p.boundary) targets.push_back(r * f.p.uv[v] + t);
  auto a = laplacian_align(f.p.uv, f.s.triangles, f.p.boundary, targets);
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  EXPECT_EQ(a->flipped, 0u);
  EXPECT_EQ(a->steps, 1);
  for (size_t v = 0; v < f.p.uv.size(); ++v)
    EXPECT_NEAR((a->uv[v] - (r * f.p.uv[v] + t)).norm(), 0.0, 1e-9) << v;
}

TEST(LaplacianAlign, AnchorsLandOnNonRigidTargetsWithoutFolds) {
  const Flat f = flat_wave(12);
  std::vector<Vec2> targets;  // squash into an ellipse and bend it
  for (uint32_t v : f.p.boundary) {
    const Vec2 q = f.p.uv[v];
    targets.push_back({1.4 * q.x() + 0.1 * q.y() * q.y(), 0.6 * q.y()});
  }
  auto a = laplacian_align(f.p.uv, f.s.triangles, f.p.boundary, targets);
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->flipped, 0u);
  EXPECT_LT(a->max_anchor_error, 1e-12);
  for (size_t k = 0; k < targets.size(); ++k)
    EXPECT_NEAR((a->uv[f.p.boundary[k]] - targets[k]).norm(), 0.0, 1e-12);
  EXPECT_TRUE(check_injective(a->uv, f.s.triangles, f.p.boundary).injective());
}

TEST(LaplacianAlign, IdentityTargetsLeaveParametrizationUnchanged) {
  const Flat f = flat_wave(6);
  std::vector<Vec2> targets;
  for (uint32_t v : f.p.boundary) targets.push_back(f.p.uv[v]);
  auto a = laplacian_align(f.p.uv, f.s.triangles, f.p.boundary, targets);
  ASSERT_TRUE(a.ok());
  for (size_t v = 0; v < f.p.uv.size(); ++v) EXPECT_NEAR((a->uv[v] - f.p.uv[v]).norm(), 0.0, 1e-10);
}

TEST(LaplacianAlign, ConvexAnchorPolygonNeverFolds) {
  // Anchors slide unevenly along a circle (order kept, polygon convex): whether or not the
  // Laplacian solve folds, the result must not (the convex-combination fallback is injective
  // for a convex anchor polygon, Tutte/Floater).
  const Flat f = flat_wave(14);
  const size_t n = f.p.boundary.size();
  for (double warp : {0.3, 0.6, 0.9}) {
    std::vector<Vec2> targets;
    for (size_t k = 0; k < n; ++k) {
      const double phi = 2 * M_PI * double(k) / double(n);
      const double psi = phi + warp * std::sin(phi);  // monotone for warp < 1
      targets.push_back(Vec2(std::cos(psi), std::sin(psi)));
    }
    auto a = laplacian_align(f.p.uv, f.s.triangles, f.p.boundary, targets);
    ASSERT_TRUE(a.ok());
    EXPECT_EQ(a->flipped, 0u) << "warp " << warp << " steps " << a->steps;
    EXPECT_LT(a->max_anchor_error, 1e-12);
    AlignOptions no_fallback;
    no_fallback.fallback_embedding = false;
    auto raw = laplacian_align(f.p.uv, f.s.triangles, f.p.boundary, targets, no_fallback);
    ASSERT_TRUE(raw.ok());
    if (raw->flipped > 0) {
      EXPECT_EQ(a->steps, 0) << "the fallback must have been taken";
    }
  }
}

TEST(LaplacianAlign, RejectsBadAnchors) {
  const Flat f = flat_wave(4);
  const std::vector<Vec2> two = {{0, 0}, {1, 1}};
  const std::vector<uint32_t> out_of_range = {0, 9999};
  EXPECT_EQ(laplacian_align(f.p.uv, f.s.triangles, out_of_range, two).status().code(),
            StatusCode::kInvalidArgument);
  const std::vector<uint32_t> dup = {3, 3};
  EXPECT_EQ(laplacian_align(f.p.uv, f.s.triangles, dup, two).status().code(),
            StatusCode::kInvalidArgument);
  const std::vector<uint32_t> one = {3};
  EXPECT_FALSE(laplacian_align(f.p.uv, f.s.triangles, one, std::span(two).first(1)).ok());
  const std::vector<Vec2> nan_target = {{0, 0}, {std::nan(""), 1}};
  const std::vector<uint32_t> ok_ids = {0, 1};
  EXPECT_FALSE(laplacian_align(f.p.uv, f.s.triangles, ok_ids, nan_target).ok());
}

}  // namespace
}  // namespace mc::match
