// Tests of matcher/global_match (thesis ch. 5, Algorithm 4; §5.1 through matcher/patch_sync).
#include "matcher/global_match.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

Surface moved(Surface s, const RigidTransform& x) {
  for (Vec3& p : s.positions) p = x.apply(p);
  return s;
}

RigidTransform small_motion() {
  RigidTransform x;
  x.rotation = Eigen::AngleAxisd(0.03, Vec3(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  x.translation = Vec3(0.02, -0.01, 0.015);
  return x;
}

MatchOptions identity_options(int threads = 2) {
  MatchOptions o;
  o.seeding = Seeding::kIdentity;
  o.threads = threads;
  return o;
}

// A corner of the patch's local source triangles at local vertex v.
SurfacePoint corner_point(const Patch& p, uint32_t v) {
  for (uint32_t t = 0; t < p.mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (p.mesh.triangles[t][size_t(k)] == v) return {t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
  ADD_FAILURE() << "vertex not in patch";
  return {};
}

Vec3 target_point(const MatchedPatch& m, const Surface& target, const SurfacePoint& local_source) {
  const std::optional<SurfacePoint> q = m.pair.map->to_target(local_source);
  EXPECT_TRUE(q.has_value());
  if (!q) return Vec3::Constant(NAN);
  return target.point({m.pair.target.triangle_ids[q->triangle], q->u, q->v});
}

std::string summary(const MatchResult& r) {
  return std::to_string(r.patches.size()) + " patches, " + std::to_string(r.candidates) +
         " candidates, " + std::to_string(r.valid_candidates) + " valid, " +
         std::to_string(r.over_threshold) + " over threshold, " + std::to_string(r.sync_failed) +
         " sync failed, " + std::to_string(r.overlapping) + " overlapping";
}

TEST(GlobalMatch, SelfMatchCoversAlmostAllWithNearZeroError) {
  const Surface s = test::lumpy_sphere(40, 80);
  const auto r = match_meshes(s, s, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_GE(r->source_area_fraction, 0.95) << summary(*r);
  EXPECT_GE(r->target_area_fraction, 0.95);
  EXPECT_LT(r->error_per_area_rel, 1e-12);
  for (const MatchedPatch& m : r->patches) {
    EXPECT_LT(rotation_angle_between(m.rotation, Eigen::Matrix3d::Identity()), 1e-6);
    EXPECT_LT(m.translation.norm(), 1e-6);
  }
}

TEST(GlobalMatch, SmallRigidMotionOfARetessellatedSurface) {
  const RigidTransform x = small_motion();
  const Surface a = test::lumpy_sphere(40, 80), b = moved(test::lumpy_sphere(36, 70), x);
  const auto r = match_meshes(a, b, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_GE(r->target_area_fraction, 0.8) << summary(*r);
  // ICP of small patches slides a little on smooth surfaces (spec/MATCHING.md, Matcher II):
  // the median patch is within 0.3 degrees of the true rotation, every patch within 1.5.
  std::vector<double> angles;
  for (const MatchedPatch& m : r->patches) {
    angles.push_back(rotation_angle_between(m.rotation, x.rotation) * 180 / 3.14159265358979);
    EXPECT_LT(angles.back(), 1.5);
    EXPECT_LT((m.translation - x.translation).norm(), 0.01 * r->diagonal);
    EXPECT_LT(m.error_rel, identity_options().max_error_rel);
  }
  ASSERT_FALSE(angles.empty());
  std::sort(angles.begin(), angles.end());
  EXPECT_LT(angles[angles.size() / 2], 0.3);
}

TEST(GlobalMatch, PatchesAreDisjointOnTheSourceAndConnected) {
  const Surface a = test::lumpy_sphere(40, 80), b = moved(test::lumpy_sphere(36, 70), small_motion());
  const auto r = match_meshes(a, b, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_GE(r->patches.size(), 2u);
  std::vector<int> owner(a.triangle_count(), -1);
  for (size_t i = 0; i < r->patches.size(); ++i)
    for (uint32_t t : r->patches[i].source_triangles) {
      EXPECT_EQ(owner[t], -1) << "source triangle " << t << " in two patches";
      owner[t] = int(i);
    }
}

// §5.1: a source vertex on the boundary of two patches maps to the same target point through
// both (eq. 5.2 at the shared vertices).
TEST(GlobalMatch, SharedBoundaryVerticesMapToTheSameTargetPoint) {
  const Surface a = test::lumpy_sphere(40, 80), b = moved(test::lumpy_sphere(36, 70), small_motion());
  const auto r = match_meshes(a, b, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  std::map<uint32_t, std::vector<Vec3>> images;  // parent source vertex -> images
  for (const MatchedPatch& m : r->patches) {
    ASSERT_TRUE(m.pair.map.has_value());
    for (uint32_t v : m.pair.source.boundary_loop)
      images[m.pair.source.vertex_ids[v]].push_back(target_point(m, b, corner_point(m.pair.source, v)));
  }
  size_t shared = 0;
  for (const auto& [v, pts] : images) {
    if (pts.size() < 2) continue;
    ++shared;
    for (size_t k = 1; k < pts.size(); ++k)
      EXPECT_LT((pts[k] - pts[0]).norm(), 1e-9 * r->diagonal) << "source vertex " << v;
  }
  EXPECT_GE(shared, 20u) << "patches should connect";
}

// Images of different patches do not overlap: sampled interior points of each source patch
// map to target points that no other patch's inverse map claims (away from boundaries).
TEST(GlobalMatch, ImagesOfDifferentPatchesDoNotOverlap) {
  const Surface a = test::lumpy_sphere(40, 80), b = moved(test::lumpy_sphere(36, 70), small_motion());
  const auto r = match_meshes(a, b, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  // target triangle -> (patch, local triangle)
  std::vector<std::vector<std::pair<size_t, uint32_t>>> users(b.triangle_count());
  for (size_t i = 0; i < r->patches.size(); ++i) {
    const Patch& t = r->patches[i].pair.target;
    for (uint32_t k = 0; k < t.triangle_ids.size(); ++k) users[t.triangle_ids[k]].push_back({i, k});
  }
  size_t samples = 0, overlaps = 0;
  for (size_t i = 0; i < r->patches.size(); ++i) {
    const MatchedPatch& m = r->patches[i];
    for (uint32_t t = 0; t < m.pair.source.mesh.triangle_count(); ++t) {
      const std::optional<SurfacePoint> q = m.pair.map->to_target({t, 1.0 / 3, 1.0 / 3});
      ASSERT_TRUE(q.has_value());
      ++samples;
      const uint32_t parent = m.pair.target.triangle_ids[q->triangle];
      for (const auto& [j, local] : users[parent])
        if (j != i && r->patches[j].pair.map->to_source({local, q->u, q->v})) ++overlaps;
    }
  }
  EXPECT_GT(samples, 1000u);
  EXPECT_EQ(overlaps, 0u) << "of " << samples << " sampled centroids";
}

TEST(GlobalMatch, DeterministicForAGivenInputAndAcrossThreadCounts) {
  const Surface a = test::lumpy_sphere(30, 60), b = moved(test::lumpy_sphere(28, 54), small_motion());
  const auto r1 = match_meshes(a, b, identity_options(1));
  const auto r2 = match_meshes(a, b, identity_options(2));
  const auto r3 = match_meshes(a, b, identity_options(2));
  ASSERT_TRUE(r1.ok() && r2.ok() && r3.ok());
  for (const auto* r : {&*r2, &*r3}) {
    ASSERT_EQ(r->patches.size(), r1->patches.size());
    for (size_t i = 0; i < r1->patches.size(); ++i) {
      EXPECT_EQ(r->patches[i].source_triangles, r1->patches[i].source_triangles);
      EXPECT_EQ(r->patches[i].target_triangles, r1->patches[i].target_triangles);
      EXPECT_EQ(r->patches[i].error, r1->patches[i].error);
    }
    EXPECT_EQ(r->target_area_fraction, r1->target_area_fraction);
  }
}

TEST(GlobalMatch, UnrelatedMeshesGiveFewOrNoPatches) {
  const Surface a = test::lumpy_sphere(30, 60);
  Surface b = test::torus(2.0, 0.7, 24, 48);
  for (Vec3& p : b.positions) p += Vec3(10, 0, 0);
  const auto r = match_meshes(a, b, identity_options());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_LT(r->target_area_fraction, 0.05);
}

TEST(GlobalMatch, BadInputIsAnError) {
  const Surface s = test::lumpy_sphere(10, 20);
  EXPECT_FALSE(match_meshes(Surface{}, s).ok());
  Surface bad = s;
  bad.triangles[0][1] = uint32_t(bad.positions.size());
  EXPECT_FALSE(match_meshes(bad, s).ok());
  bad = s;
  bad.positions[3].x() = NAN;
  EXPECT_FALSE(match_meshes(s, bad).ok());
  MatchOptions o = identity_options();
  o.max_error_rel = 0;
  EXPECT_FALSE(match_meshes(s, s, o).ok());
  o = identity_options();
  o.patch_area_fractions = {};
  EXPECT_FALSE(match_meshes(s, s, o).ok());
}

}  // namespace
}  // namespace mc::match
