// Matcher I on the corpus's `rigid` sequence, whose ground-truth motion is known
// (corpus/generator.h): seed pairs must follow the true motion. Issue "Matcher I": at least
// 80% of the seed pairs have their source point, moved by the true transform, within 2
// coarse voxels of their target point.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "corpus/generator.h"
#include "matcher/patch_pair.h"
#include "matcher/seed_points.h"

namespace mc {
namespace {

struct SeedAccuracy {
  size_t seeds = 0, within = 0;
};

SeedAccuracy seeds_against_truth(uint32_t frame_a, uint32_t frame_b) {
  corpus::GeneratorOptions o;
  o.kind = corpus::Kind::kRigid;
  o.resolution = 48;
  auto a = corpus::generate_frame(o, frame_a);
  auto b = corpus::generate_frame(o, frame_b);
  EXPECT_TRUE(a.ok() && b.ok());
  if (!a.ok() || !b.ok() || !a->transform || !b->transform) return {};
  const match::Surface source = match::surface_from_arrays(a->mesh.positions, a->mesh.triangles);
  const match::Surface target = match::surface_from_arrays(b->mesh.positions, b->mesh.triangles);
  auto seeds = match::find_seeds(source, target, {});
  EXPECT_TRUE(seeds.ok()) << seeds.status().to_string();
  if (!seeds.ok()) return {};
  // p_frame = R p_ref + t, so frame a -> frame b is R_b R_a^T (p - t_a) + t_b.
  const Eigen::Matrix3d r = b->transform->rotation * a->transform->rotation.transpose();
  const double tolerance = 2.0 * seeds->source_grid.voxel_size;
  SeedAccuracy acc;
  for (const match::SeedPair& s : seeds->seeds) {
    const match::Vec3 moved =
        r * (s.source.position - a->transform->translation) + b->transform->translation;
    ++acc.seeds;
    if ((moved - s.target.position).norm() <= tolerance) ++acc.within;
  }
  return acc;
}

TEST(RigidCorpusSeeds, ConsecutiveFramesFollowTheTrueMotion) {
  const SeedAccuracy acc = seeds_against_truth(0, 1);
  std::printf("rigid frames 0-1: %zu of %zu seeds within 2 voxels\n", acc.within, acc.seeds);
  ASSERT_GE(acc.seeds, 5u);
  EXPECT_GE(double(acc.within), 0.8 * double(acc.seeds))
      << acc.within << " of " << acc.seeds << " seeds within 2 voxels";
}

// Matcher II on the same pair: the ICP rotation of valid patch pairs is within 1 degree and the
// translation within 0.5% of the diagonal of the ground truth for at least 90% of them (issue
// "Matcher II"). Patches of 1/12 of the area of a lumpy sphere are nearly spherical: ICP on the
// patch alone turns about the sphere's centre by 1-5 degrees (18 of 23 within), whatever the
// objective, because re-tessellation noise outweighs the weak bumps. The pair matcher then
// re-estimates the motion on larger regions (PairOptions::min_icp_stability); measured 27 of
// 27. See spec/MATCHING.md, "Patch extraction and ICP".
TEST(RigidCorpusPatchPairs, IcpOfValidPairsMatchesTheTrueMotion) {
  corpus::GeneratorOptions o;
  o.kind = corpus::Kind::kRigid;
  o.resolution = 48;
  auto a = corpus::generate_frame(o, 0);
  auto b = corpus::generate_frame(o, 1);
  ASSERT_TRUE(a.ok() && b.ok() && b->transform);
  const match::Surface source = match::surface_from_arrays(a->mesh.positions, a->mesh.triangles);
  const match::Surface target = match::surface_from_arrays(b->mesh.positions, b->mesh.triangles);
  auto seeds = match::find_seeds(source, target, {});
  ASSERT_TRUE(seeds.ok());
  const match::PatchContext sc = match::make_patch_context(source);
  const match::PatchContext tc = match::make_patch_context(target);
  match::PairOptions options;
  options.patch.area = source.area() / 12.0;
  const Box3f box = bounding_box(b->mesh);
  size_t valid = 0, accurate = 0;
  for (const match::SeedPair& s : seeds->seeds) {
    auto pair = match::match_patch_pair(source, sc, s.source.point, target, tc, s.target.point,
                                        options);
    ASSERT_TRUE(pair.ok()) << pair.status().to_string();
    if (!pair->valid) continue;
    ++valid;
    const Eigen::Matrix3d dr = pair->icp.transform.rotation * b->transform->rotation.transpose();
    const double angle = std::acos(std::clamp((dr.trace() - 1.0) / 2.0, -1.0, 1.0));
    const double shift = (pair->icp.transform.translation - b->transform->translation).norm();
    if (angle <= M_PI / 180.0 && shift <= 0.005 * box.diagonal()) ++accurate;
  }
  std::printf("rigid frames 0-1: %zu valid pairs of %zu seeds, %zu within 1 deg / 0.5%%\n",
              valid, seeds->seeds.size(), accurate);
  ASSERT_GE(valid, 5u);
  EXPECT_GE(double(accurate), 0.9 * double(valid));
}

}  // namespace
}  // namespace mc
