// Tests of matcher/gabor_descriptors (thesis §3.2, eqs. 3.3-3.17, Algorithm 2): ∇¹ against
// closed-form derivatives of a Gaussian, rotation invariance on a real mesh, and that flat,
// edge and corner voxels of a cube are told apart.
#include "matcher/gabor_descriptors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

using Complex = std::complex<float>;

// Axis-aligned cube [-1, 1]³ with every face split into n x n quads (outward orientation).
Surface cube(int n) {
  Surface s;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2) {
      const uint32_t base = uint32_t(s.positions.size());
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Vec3 p;
          p[axis] = side;
          p[u] = -1.0 + 2.0 * i / n;
          p[v] = -1.0 + 2.0 * j / n;
          s.positions.push_back(p);
        }
      auto id = [&](int i, int j) { return base + uint32_t(i + (n + 1) * j); };
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          Tri a{id(i, j), id(i + 1, j), id(i + 1, j + 1)}, b{id(i, j), id(i + 1, j + 1), id(i, j + 1)};
          if (side < 0) {
            std::swap(a[1], a[2]);
            std::swap(b[1], b[2]);
          }
          s.triangles.push_back(a);
          s.triangles.push_back(b);
        }
    }
  return s;  // corners and edges are duplicated vertices: fine for voxelization
}

// Index in `d` of the shell voxel whose centre is nearest to p.
size_t nearest_shell(const VoxelGrid& g, const Vec3& p) {
  size_t best = 0;
  double bd = 1e300;
  for (size_t i = 0; i < g.shell.size(); ++i) {
    const double dd = (g.center(g.shell[i]) - p).squaredNorm();
    if (dd < bd) {
      bd = dd;
      best = i;
    }
  }
  return best;
}

TEST(Gabor, KernelIsAWindowedBessel) {
  EXPECT_DOUBLE_EQ(gabor_kernel(0.0, 3, 7.0, 1.0), 1.0);
  // j0(x) = sin x / x; first zero at k r / σ = π.
  EXPECT_NEAR(gabor_kernel(7.0 * M_PI / 2.0, 2, 7.0, 1.0), 0.0, 1e-12);
  EXPECT_NEAR(gabor_kernel(3.0, 1, 7.0, 2.0),
              std::sin(3.0 / 7.0) / (3.0 / 7.0) * std::exp(-9.0 / 98.0), 1e-12);
}

// ∇^l of a Gaussian g = exp(-|r - c|² / 2ς²) is (-1/ς²)^l R^l(r - c) g with R^l the
// Racah-normalised solid harmonics, so ||∇^l g||² = (|r - c| / ς²)^{2l} g² (the same in every
// direction: the power spectra of rotated copies agree), and on the z axis through c only
// m = 0 survives, equal to (-(z - c_z) / ς²)^l g. Central differences (eq. 3.10) damp each
// derivative by O(h² / ς²): about 2-7% of power per rank at ς = 5 voxels.
TEST(Gabor, RaiseRankMatchesClosedFormOfGaussian) {
  const std::array<int, 3> dims{40, 40, 40};
  const Vec3 c(20.0, 20.0, 20.0);
  const double sg = 5.0;
  auto gauss = [&](const Vec3& p) { return std::exp(-(p - c).squaredNorm() / (2 * sg * sg)); };
  // All at distance 9 from c, in five directions; the first on the z axis.
  const std::vector<std::array<int, 3>> points = {{20, 20, 29}, {29, 20, 20}, {24, 24, 27},
                                                   {13, 16, 16}, {16, 27, 24}};
  std::vector<uint32_t> centres;
  for (const auto& p : points) centres.push_back(uint32_t(p[0] + 40 * (p[1] + 40 * p[2])));
  const int lmax = 5;
  const VoxelBand band = make_band(dims, centres, lmax);
  ASSERT_EQ(band.depth_end.size(), size_t(lmax + 1));
  std::vector<Complex> f(band.voxels.size());
  for (size_t i = 0; i < f.size(); ++i) {
    const uint32_t v = band.voxels[i];
    f[i] = float(gauss(Vec3(v % 40, (v / 40) % 40, v / 1600)));
  }
  const double g9 = gauss(Vec3(20, 20, 29));
  for (int l = 0; l < lmax; ++l) {
    f = raise_rank(band, f, l, lmax - l - 1);
    const int rank = l + 1;
    const size_t comps = size_t(2 * rank + 1);
    const double expect = std::pow(9.0 / (sg * sg), 2 * rank) * g9 * g9;
    double lo = 1e300, hi = 0.0;
    for (size_t i = 0; i < points.size(); ++i) {
      double power = 0.0;
      for (size_t m = 0; m < comps; ++m) power += std::norm(f[i * comps + m]);
      // Measured damping: 2%, 7%, 14%, 23%, 34% for l = 1..5.
      EXPECT_NEAR(power, expect, 0.075 * rank * expect) << "l=" << rank << " point " << i;
      lo = std::min(lo, power);
      hi = std::max(hi, power);
    }
    // Measured spread over the five directions: 1.024, 1.019, 1.025, 1.039, 1.119 for l = 1..5.
    EXPECT_LT(hi / lo, 1.03 + 0.005 * rank * rank) << "l=" << rank;
    const Complex* axis = f.data();  // point 0, on the z axis
    const double m0 = std::pow(-9.0 / (sg * sg), rank) * g9;
    EXPECT_NEAR(axis[rank].real(), m0, 0.03 * rank * std::abs(m0)) << "l=" << rank;
    EXPECT_NEAR(axis[rank].imag(), 0.0, 1e-6);
    // |m| = 1..3 vanish by the grid's four-fold symmetry about the axis (m = ±4 need not).
    for (int m = 1; m <= std::min(rank, 3); ++m) {
      EXPECT_LT(std::abs(axis[rank + m]), 1e-6 * std::abs(m0) + 1e-9) << "l=" << rank;
      EXPECT_LT(std::abs(axis[rank - m]), 1e-6 * std::abs(m0) + 1e-9) << "l=" << rank;
    }
  }
  // Slots beyond the output depth are left zero.
  EXPECT_EQ(f.back(), Complex(0.0f));
}

TEST(Gabor, RejectsBadOptionsAndThinPadding) {
  const Surface s = test::uv_sphere(1.0, 16, 32);
  auto g = voxelize(s, {.coarse_cells = 16});
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(gabor_descriptors(*g, {.beta = 10}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(gabor_descriptors(*g, {.beta = 9, .l_max = 5}).status().code(),
            StatusCode::kInvalidArgument);
  auto thin = voxelize(s, {.coarse_cells = 16, .padding = 4});
  ASSERT_TRUE(thin.ok());
  EXPECT_EQ(gabor_descriptors(*thin).status().code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(gabor_descriptors(*g).ok());
}

TEST(Gabor, ThreadCountDoesNotChangeTheResult) {
  auto g = voxelize(test::uv_sphere(1.0, 24, 48), {.coarse_cells = 32});
  ASSERT_TRUE(g.ok());
  auto one = gabor_descriptors(*g, {.threads = 1});
  auto two = gabor_descriptors(*g, {.threads = 2});
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->spectra, two->spectra);
  EXPECT_EQ(one->size(), g->shell.size());
  EXPECT_EQ(one->width(), 30u);
}

TEST(Gabor, CubeFlatEdgeAndCornerVoxelsDiffer) {
  const Surface s = cube(8);
  auto g = voxelize(s, {.coarse_cells = 32});
  ASSERT_TRUE(g.ok());
  auto d = gabor_descriptors(*g);
  ASSERT_TRUE(d.ok());
  const double off = 0.5 * g->voxel_size;  // centres of voxels just inside the surface
  const double e = 1.0 - off;
  auto at = [&](double x, double y, double z) { return d->of(nearest_shell(*g, Vec3(x, y, z))); };
  const auto face1 = at(e, 0.1, -0.05), face2 = at(0.05, -e, 0.1);
  const auto edge1 = at(e, e, 0.05), edge2 = at(-0.05, -e, e);
  const auto corner1 = at(e, e, e), corner2 = at(-e, e, -e);
  const double same = std::max({descriptor_distance(face1, face2),
                                descriptor_distance(edge1, edge2),
                                descriptor_distance(corner1, corner2)});
  const double different = std::min({descriptor_distance(face1, edge1),
                                     descriptor_distance(face1, corner1),
                                     descriptor_distance(edge1, corner1)});
  EXPECT_LT(same, 0.25 * different) << "same " << same << " different " << different;
}

// Random rotation, seeded.
Eigen::Matrix3d random_rotation(uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

TEST(Gabor, RotationInvariantOnCorpusMesh) {
  Surface s;
  const std::string path = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/0001.obj";
  if (!test::read_obj(path, s)) GTEST_SKIP() << "corpus not found: " << path;
  const Eigen::Matrix3d R = random_rotation(7);
  Surface r = s;
  for (Vec3& p : r.positions) p = R * p;
  auto ga = voxelize(s);
  ASSERT_TRUE(ga.ok());
  auto gb = voxelize(r, {.voxel_size = ga->voxel_size});
  ASSERT_TRUE(gb.ok());
  auto da = gabor_descriptors(*ga, {.threads = 2});
  auto db = gabor_descriptors(*gb, {.threads = 2});
  ASSERT_TRUE(da.ok() && db.ok());
  std::mt19937 rng(3);
  std::vector<double> same, unrelated;
  for (int n = 0; n < 300; ++n) {
    const size_t i = rng() % ga->shell.size();
    const size_t j = nearest_shell(*gb, R * ga->center(ga->shell[i]));
    const size_t k = rng() % gb->shell.size();
    same.push_back(descriptor_distance(da->of(i), db->of(j)));
    unrelated.push_back(descriptor_distance(da->of(i), db->of(k)));
  }
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double ratio = median(same) / median(unrelated);
  std::cout << "median E(x, Rx) / median E(x, y) = " << ratio << "\n";
  EXPECT_LT(ratio, 0.12);  // measured 0.080 (horse-gallop frame 1, defaults)
}

}  // namespace
}  // namespace mc::match
