// Matcher I on the corpus's `rigid` sequence, whose ground-truth motion is known
// (corpus/generator.h): seed pairs must follow the true motion. Issue "Matcher I": at least
// 80% of the seed pairs have their source point, moved by the true transform, within 2
// coarse voxels of their target point.
#include <gtest/gtest.h>

#include <cstdio>

#include "corpus/generator.h"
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

}  // namespace
}  // namespace mc
