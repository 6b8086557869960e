// Tests of matcher/seed_points (thesis §3.3): on a rigidly moved, re-tessellated lumpy sphere
// the seed pairs follow the true motion; flat surfaces give no seeds; the result does not
// depend on the thread count; bad input fails cleanly.
#include "matcher/seed_points.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

// A unit sphere displaced along its normal by a few smooth bumps of different sizes: a closed
// surface with distinctive, curved features.
Vec3 lumpy(const Vec3& p) {
  static const struct { Vec3 dir; double height, width; } kBumps[] = {
      {{1, 0, 0}, 0.35, 0.35},  {{0, 1, 0.3}, 0.25, 0.5},  {{-0.5, -0.5, 0.7}, 0.3, 0.25},
      {{0.2, -1, -0.4}, 0.2, 0.3}, {{-1, 0.4, -0.6}, 0.4, 0.45}, {{0.3, 0.6, -1}, 0.15, 0.2},
      {{0.7, 0.7, 0.7}, -0.15, 0.4}};
  const Vec3 n = p.normalized();
  double r = 1.0;
  for (const auto& b : kBumps)
    r += b.height * std::exp(-(n - b.dir.normalized()).squaredNorm() / (b.width * b.width));
  return r * n;
}

Surface lumpy_sphere(int rings, int segments) {
  Surface s = test::uv_sphere(1.0, rings, segments);
  for (Vec3& p : s.positions) p = lumpy(p);
  return s;
}

struct Motion {
  Eigen::Matrix3d R;
  Vec3 t;
  Vec3 operator()(const Vec3& p) const { return R * p + t; }
};

Surface moved(Surface s, const Motion& m) {
  for (Vec3& p : s.positions) p = m(p);
  return s;
}

// Share of the seed pairs whose source point, moved by the true motion, lies within two
// coarse voxels of its target point.
double share_following(const Motion& motion) {
  const Surface source = lumpy_sphere(60, 120);
  const Surface target = moved(lumpy_sphere(71, 133), motion);  // a different tessellation
  auto r = find_seeds(source, target);
  EXPECT_TRUE(r.ok()) << r.status().to_string();
  if (!r.ok()) return 0.0;
  const double h = r->source_grid.voxel_size;
  EXPECT_EQ(r->target_grid.voxel_size, h);  // one voxel size for both meshes
  EXPECT_GE(r->seeds.size(), 8u);
  int good = 0;
  for (const SeedPair& p : r->seeds) {
    good += (motion(p.source.position) - p.target.position).norm() <= 2.0 * h;
    EXPECT_GE(std::abs(p.source_curvature), 1.0);
    EXPECT_GE(std::abs(p.target_curvature), 1.0);
    EXPECT_GE(p.distance, 0.0);
    // Anchors are surface points near their voxels' centres.
    EXPECT_LT(p.source.distance, 0.87 * h);
    EXPECT_NEAR((source.point(p.source.point) - p.source.position).norm(), 0.0, 1e-12);
    EXPECT_NEAR((target.point(p.target.point) - p.target.position).norm(), 0.0, 1e-12);
  }
  std::cout << good << " of " << r->seeds.size() << " seeds within 2 voxels\n";
  return r->seeds.empty() ? 0.0 : double(good) / double(r->seeds.size());
}

// Rotations of 8.6° and 11.5° with a translation of about 1/40 of the box: frame-to-frame
// motion. Measured: 14 of 16 and 22 of 23 seeds (at 17° it drops to 4 of 8).
TEST(Seeds, RigidPairSeedsFollowTheTrueMotion) {
  EXPECT_GE(share_following({Eigen::AngleAxisd(0.15, Vec3(0.3, -0.5, 0.8).normalized())
                                 .toRotationMatrix(),
                             Vec3(0.06, -0.04, 0.03)}),
            0.8);
  EXPECT_GE(share_following({Eigen::AngleAxisd(0.2, Vec3(-0.6, 0.2, 0.4).normalized())
                                 .toRotationMatrix(),
                             Vec3(-0.05, 0.02, 0.06)}),
            0.8);
}

TEST(Seeds, FlatSurfacesGiveNoSeeds) {
  // A large flat slab: curvature vanishes on its faces, so no region seeds there; with the
  // curvature criterion off, seeds appear.
  Surface slab;
  const int n = 24;
  for (int side = 0; side < 2; ++side)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        slab.positions.push_back({-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, side ? 0.3 : -0.3});
  auto id = [&](int side, int i, int j) { return uint32_t(side * (n + 1) * (n + 1) + i + (n + 1) * j); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      slab.triangles.push_back({id(1, i, j), id(1, i + 1, j), id(1, i + 1, j + 1)});
      slab.triangles.push_back({id(0, i, j), id(0, i + 1, j + 1), id(0, i + 1, j)});
    }
  // Two parallel open sheets: flat everywhere except at their rims.
  SeedOptions o;
  o.voxelize.coarse_cells = 32;
  auto r = find_seeds(slab, slab, o);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  for (const SeedPair& p : r->seeds) {
    // Only rim vertices (where the quadric fit sees a boundary) may pass K_min.
    const Vec3 q = p.source.position;
    EXPECT_GT(std::max(std::abs(q.x()), std::abs(q.y())), 1.0 - 3 * r->source_grid.voxel_size);
  }
  o.min_curvature = 0.0;
  auto all = find_seeds(slab, slab, o);
  ASSERT_TRUE(all.ok());
  EXPECT_GT(all->seeds.size(), r->seeds.size());
}

TEST(Seeds, DeterministicForAnyThreadCount) {
  const Surface a = lumpy_sphere(30, 60);
  const Surface b = moved(lumpy_sphere(33, 61), {Eigen::Matrix3d::Identity(), Vec3(0.05, 0, 0)});
  SeedOptions one, two;
  one.voxelize.coarse_cells = two.voxelize.coarse_cells = 40;
  one.threads = 1;
  two.threads = 2;
  two.gabor.threads = 2;
  auto r1 = find_seeds(a, b, one), r2 = find_seeds(a, b, two);
  ASSERT_TRUE(r1.ok() && r2.ok());
  ASSERT_EQ(r1->seeds.size(), r2->seeds.size());
  for (size_t i = 0; i < r1->seeds.size(); ++i) {
    EXPECT_EQ(r1->seeds[i].source_voxel, r2->seeds[i].source_voxel);
    EXPECT_EQ(r1->seeds[i].target_voxel, r2->seeds[i].target_voxel);
    EXPECT_EQ(r1->seeds[i].distance, r2->seeds[i].distance);
  }
}

TEST(Seeds, RegionsSplitTheBoxEvenly) {
  auto g = voxelize(test::uv_sphere(1.0, 16, 32), {.coarse_cells = 32, .padding = 12});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(voxel_region(*g, g->index(12, 12, 12), 4), 0);
  EXPECT_EQ(voxel_region(*g, g->index(12 + 31, 12, 12), 4), 3);
  EXPECT_EQ(voxel_region(*g, g->index(12 + 8, 12 + 16, 12 + 31), 4), 1 + 4 * (2 + 4 * 3));
  EXPECT_EQ(voxel_region(*g, g->index(0, 0, 0), 4), 0);  // padding clamps to the edge regions
}

TEST(Seeds, BadInputFails) {
  const Surface good = test::uv_sphere(1.0, 16, 32);
  Surface bad = good;
  bad.triangles[3][0] = 1u << 30;
  EXPECT_EQ(find_seeds(bad, good).status().code(), StatusCode::kBadInput);
  EXPECT_EQ(find_seeds(good, Surface{}).status().code(), StatusCode::kInvalidArgument);
  SeedOptions o;
  o.regions = 0;
  EXPECT_EQ(find_seeds(good, good, o).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace mc::match
