// Tests of matcher/nonrigid_fit: a lumpy sphere squashed into another tessellation of its
// squashed self (a motion no rigid one fits) is followed onto the target surface, close to the
// true correspondence and without folds; pairs across too large a gap or onto a surface facing
// the other way pull nothing.
#include "matcher/nonrigid_fit.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

const Vec3 kSquash{1.25, 1.25, 0.7};

Surface squashed(Surface s) {
  for (Vec3& p : s.positions) p = p.cwiseProduct(kSquash);
  return s;
}

double diagonal(const Surface& s) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : s.positions) box.extend(p);
  return box.diagonal().norm();
}

double mean_edge(const Surface& s) {
  double sum = 0;
  for (uint32_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) sum += (s.corner(t, k) - s.corner(t, (k + 1) % 3)).norm();
  return sum / double(3 * s.triangle_count());
}

ClosestPointFinder finder_of(const Surface& s) {
  auto f = ClosestPointFinder::build(s);
  EXPECT_TRUE(f.ok());
  return std::move(*f);
}

TEST(NonrigidFit, FollowsASquashOntoTheTargetWithoutFolds) {
  const Surface source = test::lumpy_sphere(30, 60);
  const Surface target = squashed(test::lumpy_sphere(26, 52));
  const ClosestPointFinder finder = finder_of(target);
  const double diag = diagonal(target), edge = mean_edge(source);
  auto distances = [&](const std::vector<Vec3>& at, double* rms) {
    double largest = 0, sum = 0;
    for (const Vec3& p : at) {
      const double d = finder.closest(p).distance;
      largest = std::max(largest, d);
      sum += d * d;
    }
    *rms = std::sqrt(sum / double(at.size()));
    return largest;
  };
  double start_rms = 0, fitted_rms = 0;
  const double start_max = distances(source.positions, &start_rms);
  const std::vector<Vec3> fitted = nonrigid_fit(source, source.positions, target, finder);
  ASSERT_EQ(fitted.size(), source.vertex_count());
  const double fitted_max = distances(fitted, &fitted_rms);
  // The rigid start is far off the target; the fit lies on it.
  EXPECT_GT(start_max, 0.05 * diag);
  EXPECT_LT(fitted_max, 0.01 * diag);
  EXPECT_LT(fitted_rms, 0.002 * diag);
  // Each vertex lands near its true image (the squash of where it was), not merely on the
  // surface: the membrane keeps the surface from sliding or bunching. (Measured: 0.6 mean edge
  // lengths off on average; the closest points of the start are 1.9 off.)
  double off = 0, projected_off = 0;
  for (size_t i = 0; i < fitted.size(); ++i) {
    const Vec3 truth = source.positions[i].cwiseProduct(kSquash);
    off += (fitted[i] - truth).norm();
    projected_off += (finder.closest(source.positions[i]).point - truth).norm();
  }
  EXPECT_LT(off / double(fitted.size()), 0.75 * edge);
  EXPECT_LT(off, 0.5 * projected_off);
  // No triangle folds or collapses: each keeps the orientation of the target under it and at
  // least a fifth of its squashed area.
  Surface moved = source;
  moved.positions = fitted;
  const Surface truth = squashed(source);
  for (uint32_t t = 0; t < moved.triangle_count(); ++t) {
    const Vec3 centroid = (moved.corner(t, 0) + moved.corner(t, 1) + moved.corner(t, 2)) / 3.0;
    const Vec3 under = target.triangle_cross(finder.closest(centroid).triangle);
    EXPECT_GT(moved.triangle_cross(t).dot(under), 0.0) << "triangle " << t;
    EXPECT_GT(moved.triangle_area(t), 0.2 * truth.triangle_area(t)) << "triangle " << t;
  }
}

TEST(NonrigidFit, PairsTooFarOrFacingAwayPullNothing) {
  const Surface source = test::lumpy_sphere(16, 32);
  const Vec3 shift{0.0, 0.0, 0.3};
  std::vector<Vec3> start = source.positions;
  for (Vec3& p : start) p += shift;
  // Far beyond max_distance_edges mean edge lengths: every vertex keeps its start.
  Surface far = source;
  for (Vec3& p : far.positions) p += Vec3(50.0, 0.0, 0.0);
  EXPECT_EQ(nonrigid_fit(source, start, far, finder_of(far)), start);
  // The same surface turned inside out, within reach: every pair faces away.
  Surface inside_out = source;
  for (Tri& t : inside_out.triangles) std::swap(t[1], t[2]);
  EXPECT_EQ(nonrigid_fit(source, start, inside_out, finder_of(inside_out)), start);
  // Facing the right way, the same start comes back onto the surface.
  const ClosestPointFinder finder = finder_of(source);
  const std::vector<Vec3> fitted = nonrigid_fit(source, start, source, finder);
  for (const Vec3& p : fitted) EXPECT_LT(finder.closest(p).distance, 0.01);
}

TEST(NonrigidFit, AStartOfAnotherSizeComesBackAsItIs) {
  const Surface source = test::lumpy_sphere(8, 16);
  const std::vector<Vec3> start(3, Vec3(1, 2, 3));
  EXPECT_EQ(nonrigid_fit(source, start, source, finder_of(source)), start);
  EXPECT_TRUE(nonrigid_fit(Surface(), {}, source, finder_of(source)).empty());
}

}  // namespace
}  // namespace mc::match
