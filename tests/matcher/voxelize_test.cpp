// Tests of matcher/voxelize (thesis §3.1, eqs. 3.1-3.2): occupancy volumes, shell voxels,
// open meshes and holes, bad input and limits.
#include "matcher/voxelize.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

double occupied_volume(const VoxelGrid& g) {
  double sum = 0.0;
  for (float a : g.alpha) sum += a;
  return sum * std::pow(g.voxel_size, 3);
}

// Removes the triangles whose centroid satisfies `drop`.
template <typename Pred>
Surface without(const Surface& s, Pred drop) {
  Surface out = s;
  out.triangles.clear();
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    const Vec3 c = (s.corner(t, 0) + s.corner(t, 1) + s.corner(t, 2)) / 3.0;
    if (!drop(c, t)) out.triangles.push_back(s.triangles[t]);
  }
  return out;
}

// Volume of the polyhedron inscribed in the sphere (divergence theorem).
double mesh_volume(const Surface& s) {
  double v = 0.0;
  for (uint32_t t = 0; t < s.triangle_count(); ++t)
    v += s.corner(t, 0).dot(s.corner(t, 1).cross(s.corner(t, 2))) / 6.0;
  return v;
}

TEST(Voxelize, SphereVolumeAndGridFromBoundingBox) {
  const Surface s = test::uv_sphere(1.0, 48, 96);
  auto g = voxelize(s);
  ASSERT_TRUE(g.ok()) << g.status().to_string();
  EXPECT_NEAR(g->voxel_size, 2.0 / 64, 1e-12);  // longest side over 64 coarse voxels
  EXPECT_EQ(g->dims[0], 64 + 2 * 12);
  EXPECT_NEAR(occupied_volume(*g), mesh_volume(s), 1e-3 * mesh_volume(s));
  for (float a : g->alpha) EXPECT_TRUE(a >= 0.0f && a <= 1.0f);
}

TEST(Voxelize, ShellVoxelsAreTheOnesTheSurfaceCrosses) {
  const Surface s = test::uv_sphere(1.0, 24, 48);
  auto g = voxelize(s, {.coarse_cells = 32});
  ASSERT_TRUE(g.ok());
  ASSERT_FALSE(g->shell.empty());
  EXPECT_TRUE(std::is_sorted(g->shell.begin(), g->shell.end()));
  ASSERT_EQ(g->shell_triangles.offsets.size(), g->shell.size() + 1);
  const double h = g->voxel_size;
  std::vector<uint8_t> in_shell(g->voxel_count(), 0);
  for (size_t i = 0; i < g->shell.size(); ++i) {
    in_shell[g->shell[i]] = 1;
    EXPECT_FALSE(g->shell_triangles.of(i).empty());
    // The sphere passes through the voxel: its centre is within half a diagonal (plus the
    // chord sag) of the unit sphere.
    EXPECT_LT(std::abs(g->center(g->shell[i]).norm() - 1.0), 0.87 * h + 0.01);
  }
  // Voxels off the shell are wholly inside or outside.
  for (size_t v = 0; v < g->voxel_count(); ++v) {
    if (in_shell[v]) continue;
    EXPECT_TRUE(g->alpha[v] == 0.0f || g->alpha[v] == 1.0f);
    EXPECT_EQ(g->alpha[v] == 1.0f, g->center(v).norm() < 1.0) << v;
  }
}

TEST(Voxelize, OpenMeshWithCapRemovedKeepsItsVolume) {
  // A sphere whose top cap (z > 0.9) is cut away: a single ray through the hole would see
  // parity 0; the six-ray vote keeps the interior.
  const Surface full = test::uv_sphere(1.0, 48, 96);
  const Surface open = without(full, [](const Vec3& c, uint32_t) { return c.z() > 0.9; });
  ASSERT_LT(open.triangle_count(), full.triangle_count());
  auto g = voxelize(open);
  ASSERT_TRUE(g.ok()) << g.status().to_string();
  EXPECT_NEAR(occupied_volume(*g), mesh_volume(full), 0.03 * mesh_volume(full));
}

TEST(Voxelize, SmallHolesDoNotLeak) {
  const Surface full = test::uv_sphere(1.0, 48, 96);
  const Surface holes = without(full, [](const Vec3&, uint32_t t) { return t % 97 == 5; });
  auto g = voxelize(holes);
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR(occupied_volume(*g), mesh_volume(full), 0.01 * mesh_volume(full));
}

TEST(Voxelize, SingleSheetVoxelizesWithoutFailure) {
  Surface sheet;
  sheet.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.2}, {0, 1, 0.2}};
  sheet.triangles = {{0, 1, 2}, {0, 2, 3}};
  auto g = voxelize(sheet, {.coarse_cells = 16});
  ASSERT_TRUE(g.ok()) << g.status().to_string();
  EXPECT_FALSE(g->shell.empty());
  EXPECT_LT(occupied_volume(*g), 0.05);  // a sheet encloses nothing
}

TEST(Voxelize, ExplicitVoxelSizeIsUsed) {
  auto g = voxelize(test::tetrahedron(), {.voxel_size = 0.25, .padding = 2});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->voxel_size, 0.25);
  EXPECT_EQ(g->dims[0], 8 + 4);
  std::array<int, 3> c{};
  EXPECT_TRUE(g->locate(Vec3(0, 0, 0), &c));
  EXPECT_FALSE(g->locate(Vec3(100, 0, 0), &c));
}

TEST(Voxelize, RejectsBadInputAndOptions) {
  Surface s = test::tetrahedron();
  EXPECT_EQ(voxelize(Surface{}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(voxelize(s, {.coarse_cells = 0}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(voxelize(s, {.fine_per_coarse = 0}).status().code(), StatusCode::kInvalidArgument);
  Surface bad_index = s;
  bad_index.triangles[0][1] = 17;
  EXPECT_EQ(voxelize(bad_index).status().code(), StatusCode::kBadInput);
  Surface nan = s;
  nan.positions[2].x() = std::nan("");
  EXPECT_EQ(voxelize(nan).status().code(), StatusCode::kBadInput);
  Surface flat_point;
  flat_point.positions = {{1, 1, 1}, {1, 1, 1}, {1, 1, 1}};
  flat_point.triangles = {{0, 1, 2}};
  EXPECT_EQ(voxelize(flat_point).status().code(), StatusCode::kBadInput);
}

TEST(Voxelize, LimitsBoundTheWork) {
  const Surface s = test::uv_sphere(1.0, 16, 32);
  EXPECT_EQ(voxelize(s, {.max_coarse_voxels = 1000}).status().code(),
            StatusCode::kLimitExceeded);
  EXPECT_EQ(voxelize(s, {.max_crossings = 1000}).status().code(), StatusCode::kLimitExceeded);
  EXPECT_EQ(voxelize(s, {.max_shell_entries = 100}).status().code(), StatusCode::kLimitExceeded);
  // A tiny voxel size asks for a huge grid: refused, not allocated.
  EXPECT_EQ(voxelize(s, {.voxel_size = 1e-7}).status().code(), StatusCode::kLimitExceeded);
}

}  // namespace
}  // namespace mc::match
