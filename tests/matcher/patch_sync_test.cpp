// Tests of matcher/patch_sync (thesis §5.1, Algorithm 5).
#include "matcher/patch_sync.h"

#include <gtest/gtest.h>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

Surface moved(Surface s) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.02, Vec3(0.2, 1.0, 0.4).normalized()).toRotationMatrix();
  for (Vec3& p : s.positions) p = r * p + Vec3(0.01, 0.02, -0.01);
  return s;
}

PairOptions options(const Surface& s, double triangles) {
  PairOptions o;
  o.patch.area = triangles * s.area() / double(s.triangle_count());
  o.icp_initial = RigidTransform{};
  o.icp.convergence = 1e-3;
  o.trim_target = false;
  return o;
}

SurfacePoint centre(uint32_t t) { return {t, 1.0 / 3, 1.0 / 3}; }

uint32_t nearest_triangle(const Surface& s, const Vec3& p) {
  uint32_t best = 0;
  for (uint32_t t = 1; t < s.triangle_count(); ++t)
    if ((s.point(centre(t)) - p).squaredNorm() < (s.point(centre(best)) - p).squaredNorm()) best = t;
  return best;
}

// The target point of local source vertex v through the pair's map.
Vec3 image_of(const PatchPair& p, const Surface& target, uint32_t v) {
  for (uint32_t t = 0; t < p.source.mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (p.source.mesh.triangles[t][size_t(k)] == v) {
        const auto q = p.map->to_target({t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0});
        EXPECT_TRUE(q.has_value());
        if (!q) return Vec3::Constant(NAN);
        return target.point({p.target.triangle_ids[q->triangle], q->u, q->v});
      }
  ADD_FAILURE() << "vertex not in patch";
  return Vec3::Constant(NAN);
}

TEST(PatchSync, ProjectionOfASurfaceOntoItselfIsTheIdentity) {
  const Surface s = test::lumpy_sphere(30, 60);
  const PatchContext c = make_patch_context(s);
  const PairOptions o = options(s, 300);
  auto pair = match_patch_pair(s, c, centre(100), s, c, centre(100), o);
  ASSERT_TRUE(pair.ok() && pair->valid) << pair->reason;
  const std::vector<uint8_t> none(s.vertex_count(), 0);
  const std::vector<SurfacePoint> images(s.vertex_count());
  auto r = synchronize_pair(*pair, {none, images}, o);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->valid);
  EXPECT_TRUE(r->projected);
  EXPECT_EQ(r->shared_vertices, 0u);
  EXPECT_LT(pair->error.e_tot_normalized, 1e-20);
  ASSERT_TRUE(pair->map.has_value());
}

// Two adjacent patches: the second, synchronized with the first's boundary images, maps every
// shared boundary vertex to the same target point (eq. 5.2 at the vertices).
TEST(PatchSync, SharedBoundaryVerticesMapToTheFirstPatchsImages) {
  const Surface a = test::lumpy_sphere(40, 80), b = moved(test::lumpy_sphere(36, 70));
  const PatchContext ca = make_patch_context(a), cb = make_patch_context(b);
  const PairOptions o = options(a, 400);
  std::vector<uint8_t> has(a.vertex_count(), 0);
  std::vector<SurfacePoint> img(a.vertex_count());
  const uint32_t t0 = nearest_triangle(b, a.point(centre(2000)));
  auto first = match_patch_pair(a, ca, centre(2000), b, cb, centre(t0), o);
  ASSERT_TRUE(first.ok() && first->valid) << first->reason;
  ASSERT_TRUE(synchronize_pair(*first, {has, img}, o).ok());
  ASSERT_TRUE(first->valid);
  const auto images = boundary_images(*first);
  ASSERT_EQ(images.size(), first->source_param.boundary.size());
  for (size_t k = 0; k < images.size(); ++k) {
    ASSERT_TRUE(images[k].has_value());
    const uint32_t v = first->source.vertex_ids[first->source_param.boundary[k]];
    has[v] = 1, img[v] = *images[k];
  }
  // A seed just outside the first patch, both meshes' first-patch triangles excluded except
  // the target's border (as global_match does, here: all target triangles stay open).
  std::vector<uint8_t> src_excluded(a.triangle_count(), 0);
  for (uint32_t t : first->source.triangle_ids) src_excluded[t] = 1;
  uint32_t seed = UINT32_MAX;
  for (uint32_t t = 0; t < a.triangle_count() && seed == UINT32_MAX; ++t) {
    if (src_excluded[t]) continue;
    for (uint32_t v : a.triangles[t])
      if (has[v]) seed = t;
  }
  ASSERT_NE(seed, UINT32_MAX);
  // The target seed: the first patch's transform applied to the source seed, nearest triangle.
  const Vec3 p = first->icp.transform.apply(a.point(centre(seed)));
  const uint32_t tseed = nearest_triangle(b, p);
  auto second = match_patch_pair(a, ca, centre(seed), b, cb, centre(tseed), o, src_excluded);
  ASSERT_TRUE(second.ok() && second->valid) << second->reason;
  auto r = synchronize_pair(*second, {has, img}, o);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_TRUE(r->valid) << second->reason;
  EXPECT_GE(r->shared_vertices, 5u);
  size_t checked = 0;
  for (uint32_t v : second->source_param.boundary) {
    const uint32_t parent = second->source.vertex_ids[v];
    if (!has[parent]) continue;
    EXPECT_LT((image_of(*second, b, v) - b.point(img[parent])).norm(), 1e-9 * 2.0) << "vertex " << parent;
    ++checked;
  }
  EXPECT_EQ(checked, r->shared_vertices);
}

TEST(PatchSync, BadArgumentsAreErrors) {
  const Surface s = test::lumpy_sphere(20, 40);
  const PatchContext c = make_patch_context(s);
  const PairOptions o = options(s, 100);
  auto pair = match_patch_pair(s, c, centre(10), s, c, centre(10), o);
  ASSERT_TRUE(pair.ok() && pair->valid);
  const std::vector<uint8_t> has(s.vertex_count(), 0);
  const std::vector<SurfacePoint> short_images(3);
  EXPECT_FALSE(synchronize_pair(*pair, {has, short_images}, o).ok());
  PatchPair invalid;
  const std::vector<SurfacePoint> images(s.vertex_count());
  EXPECT_FALSE(synchronize_pair(invalid, {has, images}, o).ok());
}

}  // namespace
}  // namespace mc::match
