// Tests of matcher/closest_point: the hierarchy finds what a search of every triangle finds
// (also on stacked copies of one square and far from the surface) and refuses a surface
// without area; the hinted search finds the same distance as the plain one from any hint;
// closest_within() finds the closest point exactly when it is nearer
// than its limit; closest_or_below() returns a point of the surface, so an upper bound of the
// distance, and the exact distance wherever it is above `below`; the area samples the checks share
// with surface_distance lie on their triangles, in proportion to area.
#include "matcher/closest_point.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "matcher/surface_distance.h"
#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

// Points near a lumpy closed surface and far from it, from a fixed generator.
std::vector<Vec3> query_points(int count, double spread) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vec3> out;
  for (int k = 0; k < count; ++k) {
    const Vec3 d = Vec3(unit(rng), unit(rng), unit(rng)).normalized();
    out.push_back(d * (1.0 + spread * unit(rng)));
  }
  return out;
}

TEST(ClosestPoint, HintedSearchFindsTheSameDistance) {
  const Surface s = test::lumpy_sphere(24, 48);
  StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(s);
  ASSERT_TRUE(finder.ok()) << finder.status().to_string();
  const std::vector<Vec3> points = query_points(500, 0.3);
  ClosestPointFinder::Hit far_hint = finder->closest(Vec3(0, 0, -3));
  ClosestPointFinder::Hit last = finder->closest(points[0]);
  for (const Vec3& p : points) {
    const ClosestPointFinder::Hit exact = finder->closest(p);
    EXPECT_NEAR(finder->closest(p, last).distance, exact.distance, 1e-12);
    EXPECT_NEAR(finder->closest(p, far_hint).distance, exact.distance, 1e-12);
    last = exact;
  }
}

TEST(ClosestPoint, WithinFindsTheClosestPointOnlyWhenItIsNearer) {
  const Surface s = test::lumpy_sphere(24, 48);
  StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(s);
  ASSERT_TRUE(finder.ok());
  int found = 0, none = 0;
  for (const Vec3& p : query_points(1000, 0.5)) {
    const ClosestPointFinder::Hit exact = finder->closest(p);
    for (const double factor : {0.5, 0.999, 1.001, 2.0}) {
      const std::optional<ClosestPointFinder::Hit> hit =
          finder->closest_within(p, factor * exact.distance);
      if (factor < 1.0) {
        EXPECT_FALSE(hit.has_value());
        none += !hit.has_value();
        continue;
      }
      ASSERT_TRUE(hit.has_value());
      EXPECT_NEAR(hit->distance, exact.distance, 1e-12);
      EXPECT_NEAR((hit->point - p).norm(), hit->distance, 1e-12);
      EXPECT_LT(hit->triangle, s.triangle_count());
      ++found;
    }
  }
  EXPECT_GT(found, 0);
  EXPECT_GT(none, 0);
  // Nothing is nearer than distance zero, nor than a negative or NaN one.
  EXPECT_FALSE(finder->closest_within(Vec3(0, 0, 0), 0.0).has_value());
  EXPECT_FALSE(finder->closest_within(Vec3(0, 0, 0), -1.0).has_value());
  EXPECT_FALSE(finder->closest_within(Vec3(0, 0, 0), std::nan("")).has_value());
  EXPECT_TRUE(
      finder->closest_within(Vec3(0, 0, 0), std::numeric_limits<double>::infinity()).has_value());
}

TEST(ClosestPoint, BelowGivesABoundAndIsExactAboveIt) {
  const Surface s = test::lumpy_sphere(24, 48);
  StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(s);
  ASSERT_TRUE(finder.ok());
  const std::vector<Vec3> points = query_points(2000, 0.05);
  ClosestPointFinder::Hit last = finder->closest(points[0]);
  int bounded = 0, exact_above = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    const Vec3& p = points[k];
    const double exact = finder->closest(p).distance;
    // Below limits from none (exact) to more than the point's distance.
    const double below = (k % 4 == 0) ? -1.0 : exact * (0.25 * double(k % 4) + 0.3);
    const ClosestPointFinder::Hit hit = finder->closest_or_below(p, last, below);
    // The point returned is on the surface and at its stated distance.
    EXPECT_NEAR((hit.point - p).norm(), hit.distance, 1e-12);
    EXPECT_NEAR(finder->closest(hit.point).distance, 0.0, 1e-9);
    EXPECT_GE(hit.distance, exact - 1e-12);
    if (hit.distance > below) {
      EXPECT_NEAR(hit.distance, exact, 1e-12) << "point " << k;
      ++exact_above;
    } else {
      ++bounded;
    }
    if (exact > below) {
      EXPECT_NEAR(hit.distance, exact, 1e-12) << "point " << k;
    }
    last = hit;
  }
  // Both branches ran: consecutive points here are near each other only by chance, so the
  // walk from the last hit often ends far from the point.
  EXPECT_GT(bounded, 0);
  EXPECT_GT(exact_above, 0);
}

TEST(ClosestPoint, BelowFromAHintOnTheOtherSide) {
  const Surface s = test::uv_sphere(1.0, 16, 32);
  StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(s);
  ASSERT_TRUE(finder.ok());
  const ClosestPointFinder::Hit far_hint = finder->closest(Vec3(0, 0, -2));
  const Vec3 p(0.0, 0.0, 1.2);
  const ClosestPointFinder::Hit exact = finder->closest(p);
  ASSERT_NEAR(exact.distance, 0.2, 1e-9);
  // Below the exact distance nothing but the closest point will do, from any hint.
  EXPECT_NEAR(finder->closest_or_below(p, far_hint, 0.1).distance, exact.distance, 1e-12);
  // Above the hint's own distance (about 2.2) the walk stops at once with a bound: a point of
  // the surface far from the closest one, within `below`.
  const ClosestPointFinder::Hit bound = finder->closest_or_below(p, far_hint, 2.5);
  EXPECT_LE(bound.distance, 2.5);
  EXPECT_GT(bound.distance, 2.0);
  EXPECT_NEAR(finder->closest(bound.point).distance, 0.0, 1e-9);
}

// The nearest point over every triangle, one by one: what the hierarchy must find.
double brute_force_distance(const Surface& s, const Vec3& p) {
  double best = HUGE_VAL;
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    if (!(s.triangle_cross(t).squaredNorm() > 0)) continue;
    const Vec3 &a = s.corner(t, 0), &b = s.corner(t, 1), &c = s.corner(t, 2);
    best = std::min(best, (project_on_triangle(p, a, b, c).point(a, b, c) - p).norm());
  }
  return best;
}

TEST(ClosestPoint, FindsWhatEveryTriangleOneByOneFinds) {
  // A closed lumpy sphere, two far-apart components, and a stack of 64 copies of one square
  // (every centroid the same, so the median split has nothing to tell apart) with a zero-area
  // triangle: near and far queries, inside and outside.
  Surface stack;
  for (int k = 0; k < 64; ++k) {
    const uint32_t o = uint32_t(stack.positions.size());
    stack.positions.insert(stack.positions.end(), {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}});
    stack.triangles.push_back({o, o + 1, o + 2});
    stack.triangles.push_back({o, o + 2, o + 3});
  }
  stack.triangles.push_back({0, 0, 1});
  for (const Surface& s : {test::lumpy_sphere(24, 48), test::two_components(), stack}) {
    StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(s);
    ASSERT_TRUE(finder.ok()) << finder.status().to_string();
    for (double spread : {0.02, 0.5, 4.0}) {
      for (const Vec3& p : query_points(300, spread)) {
        const ClosestPointFinder::Hit hit = finder->closest(p);
        EXPECT_NEAR(hit.distance, brute_force_distance(s, p), 1e-12);
        // The point is on the triangle reported, at the distance reported.
        ASSERT_LT(hit.triangle, s.triangle_count());
        const Vec3 &a = s.corner(hit.triangle, 0), &b = s.corner(hit.triangle, 1),
                   &c = s.corner(hit.triangle, 2);
        EXPECT_NEAR((project_on_triangle(hit.point, a, b, c).point(a, b, c) - hit.point).norm(),
                    0.0, 1e-12);
        EXPECT_NEAR((hit.point - p).norm(), hit.distance, 1e-12);
      }
    }
  }
}

TEST(ClosestPoint, HintAsNearAsTheWholeBoxStillMeasures) {
  // The nearest point to p is the corner of the surface's box that is a vertex of the hint's
  // triangle: no box is nearer than the hint, and the distance must still be measured.
  Surface square;
  square.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  square.triangles = {{0, 1, 2}, {0, 2, 3}};
  StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(square);
  ASSERT_TRUE(finder.ok());
  const Vec3 p(-1, -1, 0);
  for (uint32_t t : {0u, 1u}) {
    ClosestPointFinder::Hit hint;
    hint.triangle = t;
    const ClosestPointFinder::Hit hit = finder->closest(p, hint);
    EXPECT_NEAR(hit.distance, std::sqrt(2.0), 1e-12) << t;
    EXPECT_NEAR(hit.point.norm(), 0.0, 1e-12) << t;
  }
  // A query that is not a point has no distance.
  EXPECT_TRUE(std::isnan(finder->closest(Vec3(NAN, 0, 0)).distance));
}

TEST(ClosestPoint, RefusesASurfaceWithoutArea) {
  Surface flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_FALSE(ClosestPointFinder::build(flat).ok());
  flat.triangles = {{0, 1, 7}};
  EXPECT_FALSE(ClosestPointFinder::build(flat).ok());
}

TEST(AreaSamples, LieOnTheirTrianglesInProportionToArea) {
  // Two squares of areas 1 and 4 side by side, and a zero-area triangle.
  Surface s;
  s.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0},
                 {4, 0, 0}, {4, 2, 0}, {2, 2, 0}, {5, 0, 0}};
  s.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}, {8, 8, 5}};
  const std::vector<AreaSample> a = area_samples(s, 20000, 3);
  ASSERT_EQ(a.size(), 20000u);
  int in_big = 0;
  for (const AreaSample& x : a) {
    ASSERT_LT(x.triangle, 4u);  // never the zero-area triangle
    const Vec3 &p0 = s.corner(x.triangle, 0), &p1 = s.corner(x.triangle, 1),
               &p2 = s.corner(x.triangle, 2);
    const TriangleProjection pr = project_on_triangle(x.point, p0, p1, p2);
    EXPECT_NEAR((pr.point(p0, p1, p2) - x.point).norm(), 0.0, 1e-12);
    in_big += x.triangle >= 2;
  }
  EXPECT_NEAR(in_big / 20000.0, 0.8, 0.02);
  // The same seed, the same samples; another seed, others.
  const std::vector<AreaSample> b = area_samples(s, 20000, 3), c = area_samples(s, 20000, 4);
  EXPECT_EQ(a.front().point, b.front().point);
  EXPECT_EQ(a.back().point, b.back().point);
  EXPECT_NE(a.front().point, c.front().point);
  // No triangle with area: no samples.
  Surface flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_TRUE(area_samples(flat, 100, 1).empty());
}

}  // namespace
}  // namespace mc::match
