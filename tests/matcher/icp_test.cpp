// Tests of matcher/icp (thesis §4.1, Algorithm 3, eq. 4.2): a rigid pair with ground truth
// (one lumpy surface tessellated twice, the second moved), the identity-start fast path,
// closest points on triangles rather than vertices, outliers, and the ch. 7 soft constraint.
#include "matcher/icp.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>

#include <cmath>
#include <cstdio>
#include <string>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

Surface moved(Surface s, const RigidTransform& x) {
  for (Vec3& p : s.positions) p = x.apply(p);
  return s;
}

RigidTransform make_transform(double degrees, Vec3 axis, Vec3 t) {
  return {Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix(), t};
}

double diagonal(const Surface& s) {
  Eigen::AlignedBox3d box;
  for (const Vec3& p : s.positions) box.extend(p);
  return box.diagonal().norm();
}

// The target triangle whose centroid is nearest to p: a seed as coarse as a voxel seed.
SurfacePoint nearest_triangle(const Surface& s, const Vec3& p) {
  SurfacePoint best{0, 1.0 / 3, 1.0 / 3};
  double d = INFINITY;
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    const double e = (s.point({t, 1.0 / 3, 1.0 / 3}) - p).squaredNorm();
    if (e < d) {
      d = e;
      best.triangle = t;
    }
  }
  return best;
}

struct RigidPairCase {
  double degrees;
  Vec3 axis;
};

class IcpRigidPair : public ::testing::TestWithParam<RigidPairCase> {};

// The accuracy test: rotation within 1 degree and translation within 0.5% of the
// diagonal of the ground truth for at least 90% of the valid patch pairs.
TEST_P(IcpRigidPair, RecoversGroundTruthFromSeeds) {
  const RigidTransform truth = make_transform(GetParam().degrees, GetParam().axis, {0.3, -0.2, 0.5});
  const Surface src = test::lumpy_sphere(40, 80);
  const Surface tgt = moved(test::lumpy_sphere(33, 70), truth);
  const PatchContext src_ctx = make_patch_context(src), tgt_ctx = make_patch_context(tgt);
  const PatchOptions opt{.area = 0.8};
  const double diag = diagonal(tgt);
  int valid = 0, good = 0;
  for (uint32_t i = 0; i < 20; ++i) {
    const SurfacePoint seed{(i * 317 + 50) % uint32_t(src.triangle_count()), 0.3, 0.3};
    auto sp = extract_patch(src, src_ctx, seed, opt);
    ASSERT_TRUE(sp.ok());
    auto tp = extract_patch(tgt, tgt_ctx, nearest_triangle(tgt, truth.apply(src.point(seed))),
                            target_options(opt));
    ASSERT_TRUE(tp.ok());
    if (!sp->valid() || !tp->valid()) continue;
    ++valid;
    auto r = icp_from_seeds(*sp, *tp);
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    const double angle = rotation_angle_between(r->transform.rotation, truth.rotation) * 180 / M_PI;
    const double shift = (r->transform.translation - truth.translation).norm();
    good += angle < 1.0 && shift < 0.005 * diag;
    if (!(angle < 1.0 && shift < 0.005 * diag))
      std::printf("seed %u: %.3f deg, shift %.4f, rms %.2e\n", i, angle, shift, r->rms_point);
  }
  EXPECT_GE(valid, 18);
  EXPECT_GE(good, (9 * valid + 9) / 10) << "of " << valid;
}

INSTANTIATE_TEST_SUITE_P(Rotations, IcpRigidPair,
                         ::testing::Values(RigidPairCase{35, {1, 2, 3}},
                                           RigidPairCase{120, {-1, 0.5, 0.2}},
                                           RigidPairCase{175, {0, 0, 1}}));

TEST(Icp, IdentityStartRecoversSmallMotion) {
  const RigidTransform truth = make_transform(4, {0.2, 1, 0.1}, {0.02, 0.01, -0.03});
  const Surface src = test::lumpy_sphere(40, 80);
  const Surface tgt = moved(test::lumpy_sphere(33, 70), truth);
  auto sp = extract_patch(src, make_patch_context(src), {2500, 0.3, 0.3}, {.area = 1.0});
  ASSERT_TRUE(sp.ok() && sp->valid());
  auto r = icp_align(sp->mesh, tgt, RigidTransform{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->converged);
  EXPECT_LT(rotation_angle_between(r->transform.rotation, truth.rotation) * 180 / M_PI, 0.5);
  EXPECT_LT((r->transform.translation - truth.translation).norm(), 0.01);
  EXPECT_LT(r->rms_point, 0.003);
}

// The symmetric objective (Rusinkiewicz 2019) converges to the same small motion, and
// recovers a pure translation onto the identical surface exactly.
TEST(Icp, SymmetricObjectiveRecoversSmallMotion) {
  const RigidTransform truth = make_transform(4, {0.2, 1, 0.1}, {0.02, 0.01, -0.03});
  const Surface src = test::lumpy_sphere(40, 80);
  IcpOptions symmetric;
  symmetric.objective = IcpObjective::kSymmetric;
  auto sp = extract_patch(src, make_patch_context(src), {2500, 0.3, 0.3}, {.area = 1.0});
  ASSERT_TRUE(sp.ok() && sp->valid());
  auto r = icp_align(sp->mesh, moved(test::lumpy_sphere(33, 70), truth), RigidTransform{},
                     symmetric);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->converged);
  EXPECT_LT(rotation_angle_between(r->transform.rotation, truth.rotation) * 180 / M_PI, 0.5);
  EXPECT_LT((r->transform.translation - truth.translation).norm(), 0.01);
  const RigidTransform shift{Eigen::Matrix3d::Identity(), Vec3(0.01, -0.02, 0.015)};
  auto same = icp_align(sp->mesh, moved(src, shift), RigidTransform{}, symmetric);
  ASSERT_TRUE(same.ok());
  EXPECT_TRUE(same->converged);
  EXPECT_LT((same->transform.translation - shift.translation).norm(), 1e-6);
  EXPECT_LT(rotation_angle_between(same->transform.rotation, Eigen::Matrix3d::Identity()), 1e-6);
}

// Gelfand et al. 2003: a plane cannot see in-plane motion (stability ~0); a lumpy patch can.
TEST(Icp, StabilityIsZeroOnAPlaneAndPositiveOnALumpyPatch) {
  Surface plane = test::grid(8);
  auto flat = icp_align(plane, plane, RigidTransform{});
  ASSERT_TRUE(flat.ok());
  EXPECT_LT(flat->stability, 1e-9);
  const Surface src = test::lumpy_sphere(40, 80);
  auto sp = extract_patch(src, make_patch_context(src), {2500, 0.3, 0.3}, {.area = 1.0});
  ASSERT_TRUE(sp.ok() && sp->valid());
  auto lumpy = icp_align(sp->mesh, src, RigidTransform{});
  ASSERT_TRUE(lumpy.ok());
  EXPECT_GT(lumpy->stability, 1e-4);
  EXPECT_LE(lumpy->stability, 1.0);
}

// A fine grid above a plane made of two large triangles: closest VERTEX pairs would leave a
// metre-scale error; closest points on the triangles bring it to zero.
TEST(Icp, PairsWithClosestPointOnTriangles) {
  Surface target;
  target.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  target.triangles = {{0, 1, 2}, {0, 2, 3}};
  Surface source = test::grid(4);
  for (Vec3& p : source.positions) p.z() = 0.1;
  auto r = icp_align(source, target, RigidTransform{});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->converged);
  EXPECT_EQ(r->inliers, source.vertex_count());
  EXPECT_NEAR(r->transform.translation.z(), -0.1, 1e-9);
  EXPECT_LT(r->rms_point, 1e-9);
  EXPECT_LT(rotation_angle_between(r->transform.rotation, Eigen::Matrix3d::Identity()), 1e-9);
}

TEST(Icp, ZeroAreaTargetTrianglesAreIgnored) {
  Surface target;
  target.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}, {0, 0, 0}};
  target.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 4, 2}, {1, 1, 3}};  // a sliver, a repeat
  Surface source = test::grid(4);
  for (Vec3& p : source.positions) p += Vec3(-2, -2, 0.1);  // around the sliver
  auto r = icp_align(source, target, RigidTransform{});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->converged);
  EXPECT_NEAR(r->transform.translation.z(), -0.1, 1e-9);
}

TEST(Icp, SoftConstraintPullsAlongTheSlidingDirection) {
  Surface target;
  target.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  target.triangles = {{0, 1, 2}, {0, 2, 3}};
  Surface source = test::grid(4);
  for (Vec3& p : source.positions) p.z() = 0.1;
  // Point-to-plane alone cannot see a shift within the plane ...
  auto free = icp_align(source, target, RigidTransform{});
  ASSERT_TRUE(free.ok());
  EXPECT_NEAR(free->transform.translation.x(), 0.0, 1e-6);
  // ... the constraint pulls three source points 0.3 along -x (and onto the plane).
  IcpConstraint c;
  for (uint32_t v : {0u, 4u, 20u}) {
    c.source_points.push_back(source.positions[v]);
    c.target_points.push_back(source.positions[v] + Vec3(-0.3, 0, -0.1));
  }
  c.weight = 1.0;
  auto pulled = icp_align(source, target, RigidTransform{}, {}, &c);
  ASSERT_TRUE(pulled.ok());
  EXPECT_NEAR(pulled->transform.translation.x(), -0.3, 1e-6);
  EXPECT_NEAR(pulled->transform.translation.z(), -0.1, 1e-6);
}

TEST(Icp, OutliersAreRejected) {
  const RigidTransform truth = make_transform(3, {1, 0, 0}, {0.01, 0, 0});
  const Surface src = test::lumpy_sphere(40, 80);
  const Surface tgt = moved(test::lumpy_sphere(33, 70), truth);
  auto sp = extract_patch(src, make_patch_context(src), {2500, 0.3, 0.3}, {.area = 1.0});
  ASSERT_TRUE(sp.ok() && sp->valid());
  Surface noisy = sp->mesh;
  for (int k = 0; k < 20; ++k) noisy.positions.push_back(noisy.positions[size_t(k) * 7] * 1.5);
  auto r = icp_align(noisy, tgt, RigidTransform{});
  ASSERT_TRUE(r.ok());
  EXPECT_LE(r->inliers, sp->mesh.vertex_count());
  EXPECT_LT(rotation_angle_between(r->transform.rotation, truth.rotation) * 180 / M_PI, 0.5);
}

// The rigid motion that best maps points a_i to b_i (Kabsch / Umeyama without scale).
RigidTransform kabsch(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Vec3 ca = Vec3::Zero(), cb = Vec3::Zero();
  for (size_t i = 0; i < a.size(); ++i) ca += a[i] / double(a.size()), cb += b[i] / double(b.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < a.size(); ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
  RigidTransform x;
  x.rotation = svd.matrixV() * d * svd.matrixU().transpose();
  x.translation = cb - x.rotation * ca;
  return x;
}

// Real motion: horse-gallop frames 1 and 2 share connectivity, so the vertices of a source
// patch have known positions in the next frame, and their Kabsch fit is the best rigid motion
// by correspondence. ICP from the seeds (which knows nothing of the ids) must find a motion
// whose point-to-surface RMS, under ICP's own rejection rules, is no worse than 1.1 x that
// fit's, and whose RMS over all pairs is within 2 x, for 90% of the patches (measured: at
// most 1.07 and 1.73). The motion is not rigid and the surface slides along itself, so the
// transforms need not be equal; ICP's robust optimum fits the rigid part and rejects the
// rest, which is why the all-pairs RMS can be higher than the correspondence fit's.
TEST(IcpCorpus, HorseGallopAgreesWithKnownCorrespondences) {
  Surface a, b;
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/";
  if (!test::read_obj(dir + "0001.obj", a) || !test::read_obj(dir + "0002.obj", b))
    GTEST_SKIP() << "no horse-gallop in ../shared";
  ASSERT_EQ(a.triangles, b.triangles);
  const PatchContext ca = make_patch_context(a), cb = make_patch_context(b);
  const PatchOptions opt{.area = 0.01 * a.area()};
  int pairs = 0, good = 0, good_full = 0;
  for (uint32_t i = 0; i < 40; ++i) {
    const SurfacePoint seed{(i * 7919u) % uint32_t(a.triangle_count()), 0.3, 0.3};
    auto sp = extract_patch(a, ca, seed, opt);
    auto tp = extract_patch(b, cb, seed, target_options(opt));
    ASSERT_TRUE(sp.ok() && tp.ok());
    if (!sp->valid() || !tp->valid()) continue;
    ++pairs;
    std::vector<Vec3> next;
    for (uint32_t v : sp->vertex_ids) next.push_back(b.positions[v]);
    const RigidTransform truth = kabsch(sp->mesh.positions, next);
    auto r = icp_from_seeds(*sp, *tp);
    ASSERT_TRUE(r.ok());
    // Both transforms measured the same way, with ICP's own rejection rules (its objective),
    // and with every pair kept but those overhanging the target's boundary (full RMS).
    IcpOptions own, full;
    own.max_iterations = full.max_iterations = 0;
    full.outlier_factor = 1e9;
    full.max_normal_angle_deg = 180;
    auto own_truth = icp_align(sp->mesh, tp->mesh, truth, own);
    auto own_icp = icp_align(sp->mesh, tp->mesh, r->transform, own);
    auto full_truth = icp_align(sp->mesh, tp->mesh, truth, full);
    auto full_icp = icp_align(sp->mesh, tp->mesh, r->transform, full);
    ASSERT_TRUE(own_truth.ok() && own_icp.ok() && full_truth.ok() && full_icp.ok());
    const double own_ratio = own_icp->rms_point / own_truth->rms_point;
    const double full_ratio = full_icp->rms_point / full_truth->rms_point;
    good += own_ratio <= 1.1;
    good_full += full_ratio <= 2.0;
    if (own_ratio > 1.1 || full_ratio > 2.0)
      std::printf("seed %u: rms ratio icp / known fit: %.2f own, %.2f full\n", i, own_ratio,
                  full_ratio);
  }
  EXPECT_GE(pairs, 36);
  EXPECT_GE(good, (9 * pairs + 9) / 10) << "of " << pairs;
  EXPECT_GE(good_full, (9 * pairs + 9) / 10) << "of " << pairs;
}

// Non-rigid motion makes point-to-plane ICP hop between nearly equal pairings; the cycle rule
// (IcpOptions::cycle_tolerance) ends those runs as converged. Measured on these 40 patches:
// without it (cycle_tolerance 0) about half do not converge within 60 iterations.
TEST(IcpCorpus, HorseGallopPatchesConverge) {
  Surface a, b;
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/";
  if (!test::read_obj(dir + "0001.obj", a) || !test::read_obj(dir + "0002.obj", b))
    GTEST_SKIP() << "no horse-gallop in ../shared";
  const PatchContext ca = make_patch_context(a), cb = make_patch_context(b);
  const PatchOptions opt{.area = 500 * a.area() / double(a.triangle_count())};
  IcpOptions strict;
  strict.cycle_tolerance = 0;
  int pairs = 0, converged = 0, converged_strict = 0;
  for (uint32_t i = 0; i < 40; ++i) {
    const SurfacePoint seed{(i * 7919u) % uint32_t(a.triangle_count()), 1.0 / 3, 1.0 / 3};
    auto sp = extract_patch(a, ca, seed, opt);
    auto tp = extract_patch(b, cb, seed, target_options(opt));
    ASSERT_TRUE(sp.ok() && tp.ok());
    if (!sp->valid() || !tp->valid()) continue;
    ++pairs;
    auto r = icp_from_seeds(*sp, *tp);
    auto s = icp_from_seeds(*sp, *tp, strict);
    ASSERT_TRUE(r.ok() && s.ok());
    converged += r->converged;
    converged_strict += s->converged;
  }
  std::printf("horse-gallop 0001-0002: %d of %d ICP runs converged (%d without the cycle rule)\n",
              converged, pairs, converged_strict);
  EXPECT_GE(pairs, 36);
  EXPECT_GE(converged, (9 * pairs + 9) / 10) << "of " << pairs;
}

TEST(Icp, BadInputsAreErrors) {
  const Surface t = test::tetrahedron();
  EXPECT_FALSE(icp_align(Surface{}, t, RigidTransform{}).ok());
  EXPECT_FALSE(icp_align(t, Surface{}, RigidTransform{}).ok());
  IcpConstraint c;
  c.source_points.push_back(Vec3::Zero());
  EXPECT_FALSE(icp_align(t, t, RigidTransform{}, {}, &c).ok());
  Surface broken = t;
  broken.triangles.push_back({0, 1, 9});
  EXPECT_FALSE(icp_align(t, broken, RigidTransform{}).ok());
  Surface nan = t;
  nan.positions[0].x() = std::nan("");
  EXPECT_FALSE(icp_align(nan, t, RigidTransform{}).ok());
  EXPECT_FALSE(icp_align(t, nan, RigidTransform{}).ok());
}

// A target made ready once (IcpTarget) gives every alignment the result icp_align() gives
// against the surface itself, for either objective, with or without a constraint, however many
// alignments it serves; and it refuses what icp_align() refuses.
TEST(Icp, PreparedTargetAlignsAsTheSurfaceDoes) {
  const RigidTransform truth = make_transform(4, {0.2, 1, 0.1}, {0.02, 0.01, -0.03});
  const Surface src = test::lumpy_sphere(40, 80);
  const Surface tgt = moved(test::lumpy_sphere(33, 70), truth);
  auto prepared = IcpTarget::make(tgt);
  ASSERT_TRUE(prepared.ok());
  EXPECT_EQ(&prepared->surface(), &tgt);
  IcpOptions symmetric;
  symmetric.objective = IcpObjective::kSymmetric;
  IcpConstraint pull;
  pull.source_points = {src.positions[0], src.positions[7]};
  pull.target_points = {truth.apply(src.positions[0]) + Vec3(0.01, 0, 0),
                        truth.apply(src.positions[7])};
  pull.weight = 0.5;
  int patches = 0;
  for (uint32_t seed : {0u, 900u, 2500u}) {
    auto sp = extract_patch(src, make_patch_context(src), {seed, 0.3, 0.3}, {.area = 1.0});
    ASSERT_TRUE(sp.ok());
    if (!sp->valid()) continue;
    ++patches;
    for (const IcpOptions& options : {IcpOptions{}, symmetric})
      for (const IcpConstraint* c :
           {static_cast<const IcpConstraint*>(nullptr), static_cast<const IcpConstraint*>(&pull)}) {
        auto direct = icp_align(sp->mesh, tgt, RigidTransform{}, options, c);
        auto via = icp_align(sp->mesh, *prepared, RigidTransform{}, options, c);
        ASSERT_TRUE(direct.ok() && via.ok());
        EXPECT_EQ(via->transform.rotation, direct->transform.rotation);
        EXPECT_EQ(via->transform.translation, direct->transform.translation);
        EXPECT_EQ(via->iterations, direct->iterations);
        EXPECT_EQ(via->inliers, direct->inliers);
        EXPECT_EQ(via->rms, direct->rms);
      }
  }
  EXPECT_GE(patches, 2);
  EXPECT_FALSE(IcpTarget::make(Surface{}).ok());
  Surface broken = test::tetrahedron();
  broken.triangles.push_back({0, 1, 9});
  EXPECT_FALSE(IcpTarget::make(broken).ok());
  Surface nan = test::tetrahedron();
  nan.positions[0].x() = std::nan("");
  EXPECT_FALSE(IcpTarget::make(nan).ok());
  const Surface t = test::tetrahedron();
  auto tetra = IcpTarget::make(t);
  ASSERT_TRUE(tetra.ok());
  EXPECT_FALSE(icp_align(Surface{}, *tetra, RigidTransform{}).ok());
  IcpConstraint uneven;
  uneven.source_points.push_back(Vec3::Zero());
  EXPECT_FALSE(icp_align(t, *tetra, RigidTransform{}, {}, &uneven).ok());
}

TEST(Icp, TransformAlgebra) {
  const RigidTransform a = make_transform(30, {1, 1, 0}, {1, 2, 3});
  const RigidTransform b = make_transform(-70, {0, 1, 1}, {-1, 0, 2});
  const Vec3 p(0.3, -0.7, 2.0);
  EXPECT_NEAR(((a * b).apply(p) - a.apply(b.apply(p))).norm(), 0, 1e-12);
  EXPECT_NEAR((a.inverse().apply(a.apply(p)) - p).norm(), 0, 1e-12);
  EXPECT_NEAR(rotation_angle_between(a.rotation, a.rotation), 0, 1e-7);
  EXPECT_NEAR(rotation_angle_between(Eigen::Matrix3d::Identity(), a.rotation) * 180 / M_PI, 30,
              1e-9);
}

}  // namespace
}  // namespace mc::match
