// Tests of matcher/surface_distance: exact distances on shapes with known answers (parallel
// planes, concentric spheres, nested squares), symmetry of the two directions, PSNR from the
// MSEs, determinism of the samples, and rejection of bad input.
#include "matcher/surface_distance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

// The square [0, size]^2 at height z, split into n x n cells of two triangles, facing +z.
Surface grid_square(double size, int n, double z) {
  Surface s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.positions.push_back({size * i / n, size * j / n, z});
  auto id = [n](int i, int j) { return uint32_t(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return s;
}

TEST(SurfaceDistance, SurfaceAgainstItselfIsZero) {
  StatusOr<SurfaceIndex> a = SurfaceIndex::build(test::uv_sphere(1.0, 16, 32));
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  StatusOr<SurfaceDistance> d = surface_distance(*a, *a, 2.0);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->hausdorff, 0.0, 1e-12);
  EXPECT_NEAR(d->rms, 0.0, 1e-12);
  EXPECT_EQ(d->d1_psnr, std::numeric_limits<double>::infinity());
}

TEST(SurfaceDistance, ParallelPlanesAreTheirOffsetApart) {
  const Surface a = grid_square(1.0, 8, 0.0), b = grid_square(1.0, 5, 0.01);
  StatusOr<SurfaceDistance> d = surface_distance(a, b, 1.0);
  ASSERT_TRUE(d.ok()) << d.status().to_string();
  EXPECT_NEAR(d->hausdorff, 0.01, 1e-12);
  EXPECT_NEAR(d->rms, 0.01, 1e-12);
  EXPECT_NEAR(d->a_to_b.sample_mean, 0.01, 1e-12);
  EXPECT_NEAR(d->b_to_a.vertex_max, 0.01, 1e-12);
  // Point-to-plane error sees only the offset along the normal; point-to-point adds the
  // spacing of the other cloud.
  EXPECT_NEAR(d->a_to_b.d2_mse, 1e-4, 1e-10);
  EXPECT_GE(d->a_to_b.d1_mse, d->a_to_b.d2_mse);
  EXPECT_NEAR(d->d2_psnr, 10 * std::log10(1.0 / 1e-4), 1e-6);
  EXPECT_GE(d->d2_psnr, d->d1_psnr);
}

TEST(SurfaceDistance, ConcentricSpheres) {
  const Surface a = test::uv_sphere(1.0, 64, 128), b = test::uv_sphere(1.1, 48, 96);
  StatusOr<SurfaceDistance> d = surface_distance(a, b, 2.2);
  ASSERT_TRUE(d.ok());
  // Chords of the tessellations cut inside the spheres by at most r (1 - cos(pi / rings)).
  EXPECT_NEAR(d->hausdorff, 0.1, 0.004);
  EXPECT_NEAR(d->rms, 0.1, 0.004);
  EXPECT_NEAR(d->a_to_b.sample_mean, 0.1, 0.004);
  EXPECT_NEAR(d->b_to_a.sample_mean, 0.1, 0.004);
}

TEST(SurfaceDistance, DirectionsDifferForNestedSquares) {
  const Surface small = grid_square(1.0, 4, 0.0), big = grid_square(2.0, 4, 0.0);
  StatusOr<SurfaceDistance> d = surface_distance(small, big, 2.0);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->a_to_b.max(), 0.0, 1e-12);
  EXPECT_NEAR(d->b_to_a.vertex_max, std::sqrt(2.0), 1e-12);  // the corner (2, 2)
  EXPECT_NEAR(d->hausdorff, std::sqrt(2.0), 1e-12);
  EXPECT_GT(d->b_to_a.sample_rms, 0.3);
  EXPECT_EQ(d->rms, d->b_to_a.sample_rms);
  // Swapping the arguments swaps the directions.
  StatusOr<SurfaceDistance> e = surface_distance(big, small, 2.0);
  ASSERT_TRUE(e.ok());
  EXPECT_NEAR(e->a_to_b.vertex_max, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e->hausdorff, d->hausdorff, 1e-12);
}

TEST(SurfaceDistance, SamplesAreDeterministicAndAreaWeighted) {
  const Surface a = test::uv_sphere(1.0, 12, 24), b = test::uv_sphere(1.05, 10, 20);
  SamplingOptions o;
  o.samples = 5000;
  StatusOr<SurfaceDistance> d1 = surface_distance(a, b, 2.0, o);
  StatusOr<SurfaceDistance> d2 = surface_distance(a, b, 2.0, o);
  ASSERT_TRUE(d1.ok() && d2.ok());
  EXPECT_EQ(d1->rms, d2->rms);
  EXPECT_EQ(d1->d1_psnr, d2->d1_psnr);
  StatusOr<SurfaceIndex> ia = SurfaceIndex::build(a, o);
  ASSERT_TRUE(ia.ok());
  EXPECT_EQ(ia->sample_count(), 5000u);
  EXPECT_EQ(ia->vertex_count(), a.vertex_count());
  EXPECT_NEAR(ia->area(), a.area(), 1e-9);
}

// The queries run in parallel; every field is the same, to the bit, on any number of threads.
TEST(SurfaceDistance, ThreadCountDoesNotChangeTheResult) {
  const Surface a = test::uv_sphere(1.0, 40, 80), b = test::uv_sphere(1.05, 33, 61);
  SamplingOptions one;
  one.samples = 30000;
  one.threads = 1;
  SamplingOptions three = one;
  three.threads = 3;
  StatusOr<SurfaceDistance> d1 = surface_distance(a, b, 2.0, one);
  StatusOr<SurfaceDistance> d3 = surface_distance(a, b, 2.0, three);
  ASSERT_TRUE(d1.ok() && d3.ok());
  EXPECT_EQ(d1->hausdorff, d3->hausdorff);
  EXPECT_EQ(d1->rms, d3->rms);
  EXPECT_EQ(d1->a_to_b.sample_mean, d3->a_to_b.sample_mean);
  EXPECT_EQ(d1->b_to_a.vertex_max, d3->b_to_a.vertex_max);
  EXPECT_EQ(d1->d1_psnr, d3->d1_psnr);
  EXPECT_EQ(d1->d2_psnr, d3->d2_psnr);
  EXPECT_GT(d1->hausdorff, 0.04);  // a real measurement, not two empty ones
}

TEST(SurfaceDistance, WithoutSamplesTheRmsUsesVertices) {
  SamplingOptions o;
  o.samples = 0;
  StatusOr<SurfaceDistance> d =
      surface_distance(grid_square(1.0, 3, 0.0), grid_square(1.0, 3, 0.5), 1.0, o);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d->rms, 0.5, 1e-12);
}

TEST(SurfaceDistance, RejectsBadInput) {
  const Surface good = test::tetrahedron();
  EXPECT_EQ(SurfaceIndex::build(Surface{}).status().code(), StatusCode::kInvalidArgument);
  Surface nan = good;
  nan.positions[1].x() = std::nan("");
  EXPECT_EQ(SurfaceIndex::build(nan).status().code(), StatusCode::kInvalidArgument);
  Surface out_of_range = good;
  out_of_range.triangles[0][2] = 99;
  EXPECT_EQ(SurfaceIndex::build(out_of_range).status().code(), StatusCode::kInvalidArgument);
  Surface flat;
  flat.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_EQ(SurfaceIndex::build(flat).status().code(), StatusCode::kInvalidArgument);
  SamplingOptions too_many;
  too_many.samples = kMaxDistanceSamples + 1;
  EXPECT_EQ(SurfaceIndex::build(good, too_many).status().code(), StatusCode::kInvalidArgument);
  StatusOr<SurfaceIndex> ia = SurfaceIndex::build(good);
  ASSERT_TRUE(ia.ok());
  EXPECT_EQ(surface_distance(*ia, *ia, 0.0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(surface_distance(*ia, *ia, std::nan("")).status().code(),
            StatusCode::kInvalidArgument);
}

// grid_hausdorff(): the regular grid on every triangle, against the other surface exactly.
TEST(GridHausdorff, ParallelPlanesAreTheirOffsetApart) {
  const Surface a = grid_square(1.0, 8, 0.0), b = grid_square(1.0, 5, 0.01);
  for (uint32_t n : {1u, 4u, 16u}) {
    StatusOr<double> d = grid_hausdorff(a, b, n);
    ASSERT_TRUE(d.ok()) << d.status().to_string();
    EXPECT_NEAR(*d, 0.01, 1e-12) << n;
  }
}

// A grid of 2n intervals holds every point of the grid of n, so it never reads less; on
// concentric spheres it converges to the radial gap, as surface_distance() does, and does not
// depend on the thread count.
TEST(GridHausdorff, FinerGridsReadAtLeastAsMuch) {
  const Surface a = test::uv_sphere(1.0, 24, 48), b = test::uv_sphere(1.1, 16, 32);
  StatusOr<double> d4 = grid_hausdorff(a, b, 4), d8 = grid_hausdorff(a, b, 8),
                   d8_one = grid_hausdorff(a, b, 8, 1);
  ASSERT_TRUE(d4.ok() && d8.ok() && d8_one.ok());
  EXPECT_GE(*d8, *d4);
  EXPECT_EQ(*d8, *d8_one);
  // Chords cut inside the spheres by at most r (1 - cos(pi / rings)): 0.0085 and 0.021 here.
  EXPECT_GT(*d8, 0.1);
  EXPECT_LT(*d8, 0.1 + 0.022);
  StatusOr<double> swapped = grid_hausdorff(b, a, 8);
  ASSERT_TRUE(swapped.ok());
  EXPECT_EQ(*swapped, *d8);
}

TEST(GridHausdorff, RejectsBadInput) {
  const Surface good = test::tetrahedron();
  EXPECT_EQ(grid_hausdorff(good, good, 0).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(grid_hausdorff(good, good, kMaxGridIntervals + 1).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_FALSE(grid_hausdorff(Surface{}, good, 4).ok());
  Surface out_of_range = good;
  out_of_range.triangles[0][2] = 99;
  EXPECT_FALSE(grid_hausdorff(good, out_of_range, 4).ok());
  StatusOr<double> self = grid_hausdorff(good, good, 4);
  ASSERT_TRUE(self.ok());
  EXPECT_NEAR(*self, 0.0, 1e-12);
}

}  // namespace
}  // namespace mc::match
