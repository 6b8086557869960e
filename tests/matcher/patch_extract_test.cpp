// Tests of matcher/patch_extract (thesis §4.1): geodesic growth, target growth, exclusion,
// trimming (hole filling, dropped fans) and rejection of malformed patches with reasons.
#include "matcher/patch_extract.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <set>
#include <string>

#include "matcher/manifold.h"
#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

constexpr SurfacePoint kCentre{0, 1.0 / 3, 1.0 / 3};

StatusOr<Patch> extract(const Surface& s, SurfacePoint seed, PatchOptions o,
                        std::span<const uint8_t> excluded = {}) {
  return extract_patch(s, make_patch_context(s), seed, o, excluded);
}

// The loop visits every boundary vertex once, along boundary edges, with the patch on the
// left: each step (a, b) is a directed edge of some patch triangle.
void expect_ordered_loop(const Patch& p) {
  std::set<std::pair<uint32_t, uint32_t>> directed;
  for (const Tri& t : p.mesh.triangles)
    for (int k = 0; k < 3; ++k) directed.insert({t[k], t[(k + 1) % 3]});
  const ManifoldReport r = check_manifold(p.mesh.triangles, p.mesh.vertex_count());
  ASSERT_EQ(p.boundary_loop.size(), r.boundary_edges);
  for (size_t i = 0; i < p.boundary_loop.size(); ++i) {
    const uint32_t a = p.boundary_loop[i], b = p.boundary_loop[(i + 1) % p.boundary_loop.size()];
    EXPECT_TRUE(directed.count({a, b})) << i;
    EXPECT_FALSE(directed.count({b, a})) << i;  // a boundary edge has one triangle
  }
}

TEST(PatchExtract, GrowsDiskToRequestedArea) {
  const Surface s = test::lumpy_sphere(40, 80);
  const uint32_t seed_tri = 3000;
  auto p = extract(s, {seed_tri, 0.2, 0.3}, {.area = 0.5});
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  ASSERT_TRUE(p->valid()) << patch_reject_name(p->reject);
  EXPECT_GE(p->area, 0.5);
  EXPECT_LT(p->area, 0.55);
  EXPECT_NEAR(p->area, p->mesh.area(), 1e-12);
  EXPECT_TRUE(check_manifold(p->mesh.triangles, p->mesh.vertex_count()).is_disk());
  expect_ordered_loop(*p);
  // Local ids map back to the parent, and the seed triangle is in the patch.
  for (size_t t = 0; t < p->triangle_ids.size(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(p->vertex_ids[p->mesh.triangles[t][k]], s.triangles[p->triangle_ids[t]][k]);
  EXPECT_NE(std::find(p->triangle_ids.begin(), p->triangle_ids.end(), seed_tri),
            p->triangle_ids.end());
  // Dijkstra distances bound the straight-line distance from the seed point from above.
  for (size_t v = 0; v < p->vertex_ids.size(); ++v)
    EXPECT_GE(p->vertex_distance[v] + 1e-12, (p->mesh.positions[v] - p->seed_position).norm());
}

TEST(PatchExtract, RadiusLimitAndLargerTarget) {
  const Surface s = test::lumpy_sphere(40, 80);
  PatchOptions o{.radius = 0.4};
  auto p = extract(s, {1234, 0.3, 0.3}, o);
  ASSERT_TRUE(p.ok());
  ASSERT_TRUE(p->valid());
  EXPECT_LE(p->radius, 0.4);
  EXPECT_GT(p->radius, 0.3);
  auto t = extract(s, {1234, 0.3, 0.3}, target_options(o));
  ASSERT_TRUE(t.ok());
  ASSERT_TRUE(t->valid());
  EXPECT_GT(t->area, 1.6 * p->area);
  const std::set<uint32_t> big(t->triangle_ids.begin(), t->triangle_ids.end());
  for (uint32_t x : p->triangle_ids) EXPECT_TRUE(big.count(x));
}

TEST(PatchExtract, ExcludedTrianglesAreNeverUsed) {
  const Surface s = test::lumpy_sphere(40, 80);
  std::vector<uint8_t> excluded(s.triangle_count(), 0);
  auto first = extract(s, {3000, 0.3, 0.3}, {.area = 0.4});
  ASSERT_TRUE(first.ok() && first->valid());
  for (uint32_t t : first->triangle_ids) excluded[t] = 1;
  // A seed next to the matched region grows around it, not into it.
  const uint32_t near = first->triangle_ids.back();
  uint32_t seed = near;
  for (uint32_t t = 0; t < s.triangle_count(); ++t)
    if (!excluded[t] && (s.point({t, 0.3, 0.3}) - s.point({near, 0.3, 0.3})).norm() < 0.1) {
      seed = t;
      break;
    }
  ASSERT_FALSE(excluded[seed]);
  auto second = extract(s, {seed, 0.3, 0.3}, {.area = 0.4}, excluded);
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(second->valid()) << patch_reject_name(second->reject);
  for (uint32_t t : second->triangle_ids) EXPECT_FALSE(excluded[t]);
  auto blocked = extract(s, {first->triangle_ids[0], 0.3, 0.3}, {.area = 0.4}, excluded);
  ASSERT_TRUE(blocked.ok());
  EXPECT_EQ(blocked->reject, PatchReject::kSeedExcluded);
}

// A grid with its centre vertex lifted into a spike: the spike's fan lies farther away
// geodesically than the grid around it, so radius growth leaves a hole.
Surface spiked_grid() {
  Surface s = test::grid(8);
  s.positions[4 * 9 + 4].z() = 10.0;
  return s;
}

TEST(PatchExtract, FillsSmallEnclosedHole) {
  const Surface s = spiked_grid();
  // Seed in a triangle near the centre (quad (3, 2)).
  const SurfacePoint seed{2 * (3 * 8 + 2), 0.3, 0.3};
  auto kept = extract(s, seed, {.radius = 6.0});
  ASSERT_TRUE(kept.ok());
  ASSERT_TRUE(kept->valid()) << patch_reject_name(kept->reject);
  EXPECT_EQ(kept->holes_filled, 1u);
  auto raw = extract(s, seed, {.radius = 6.0, .trim = false});
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->reject, PatchReject::kMultipleBoundaries);
  EXPECT_EQ(kept->triangle_ids.size(), raw->triangle_ids.size() + 6);
}

// Two grids pinched at one shared vertex (grid A's corner (4,4) is grid B's corner (0,0)).
Surface pinched_grids() {
  Surface a = test::grid(4);
  const Surface b = test::grid(4);
  const uint32_t n = uint32_t(a.positions.size()), pinch = 24;
  std::vector<uint32_t> id(b.positions.size());
  for (uint32_t v = 0; v < b.positions.size(); ++v) {
    if (v == 0) {
      id[v] = pinch;
      continue;
    }
    id[v] = uint32_t(a.positions.size());
    a.positions.push_back(b.positions[v] + Vec3(4, 4, 0.5 * b.positions[v].x()));
  }
  (void)n;
  for (const Tri& t : b.triangles) a.triangles.push_back({id[t[0]], id[t[1]], id[t[2]]});
  return a;
}

TEST(PatchExtract, DropsFansHangingOnAPinchVertex) {
  const Surface s = pinched_grids();
  EXPECT_EQ(check_manifold(s.triangles, s.vertex_count()).nonmanifold_vertices, 1u);
  auto p = extract(s, {2 * (2 * 4 + 2), 0.3, 0.3}, {.radius = 4.0});
  ASSERT_TRUE(p.ok());
  ASSERT_TRUE(p->valid()) << patch_reject_name(p->reject);
  EXPECT_GT(p->triangles_trimmed, 0u);
  for (uint32_t t : p->triangle_ids) EXPECT_LT(t, 32u);  // only grid A survives
  PatchStats stats;
  stats.add_patch(*p);
  EXPECT_EQ(stats.extracted, 1u);
  EXPECT_EQ(stats.triangles_trimmed, p->triangles_trimmed);
}

// An open tube of radius 0.2 and length 10 (two boundary loops).
Surface tube() {
  Surface s;
  const int rings = 100, segments = 16;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * M_PI * j / segments;
      s.positions.push_back({0.2 * std::cos(a), 0.2 * std::sin(a), 10.0 * i / rings});
    }
  auto id = [&](int i, int j) { return uint32_t(i * segments + j % segments); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      s.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return s;
}

TEST(PatchExtract, ShrinksAnnulusOnThinTubeToADisk) {
  const Surface s = tube();
  const SurfacePoint seed{2 * (50 * 16 + 3), 0.3, 0.3};
  auto raw = extract(s, seed, {.area = 2.0, .shrink_to_disk = false});
  ASSERT_TRUE(raw.ok());
  EXPECT_EQ(raw->reject, PatchReject::kMultipleBoundaries);
  auto p = extract(s, seed, {.area = 2.0});
  ASSERT_TRUE(p.ok());
  ASSERT_TRUE(p->valid()) << patch_reject_name(p->reject);
  EXPECT_TRUE(p->shrunk);
  EXPECT_TRUE(check_manifold(p->mesh.triangles, p->mesh.vertex_count()).is_disk());
  EXPECT_LT(p->area, 2.0);
  EXPECT_GT(p->area, 0.3);  // most of a band around the tube, cut open
  EXPECT_EQ(p->triangles_trimmed, raw->triangle_ids.size() - p->triangle_ids.size());
}

std::vector<uint32_t> all_triangles(const Surface& s) {
  std::vector<uint32_t> t(s.triangle_count());
  for (uint32_t i = 0; i < t.size(); ++i) t[i] = i;
  return t;
}

PatchReject reason(const Surface& s, std::vector<uint32_t> tris) {
  auto p = patch_from_triangles(s, tris);
  EXPECT_TRUE(p.ok());
  return p.ok() ? p->reject : PatchReject::kEmpty;
}

TEST(PatchValidate, MalformedPatchesAreRejectedWithReasons) {
  const Surface g = test::grid(4);
  EXPECT_EQ(reason(g, all_triangles(g)), PatchReject::kNone);
  // Quads (0,0) and (1,1) touch only at a vertex: a fan that is not connectable.
  EXPECT_EQ(reason(g, {0, 1, 2 * 5, 2 * 5 + 1}), PatchReject::kNonmanifoldVertex);
  // All quads but (1,1): an extra boundary loop.
  std::vector<uint32_t> holed;
  for (uint32_t t = 0; t < g.triangle_count(); ++t)
    if (t / 2 != 5) holed.push_back(t);
  EXPECT_EQ(reason(g, holed), PatchReject::kMultipleBoundaries);
  // A torus minus one quad: one boundary loop, genus 1.
  const Surface torus = test::torus();
  std::vector<uint32_t> handle = all_triangles(torus);
  handle.erase(handle.begin(), handle.begin() + 2);
  EXPECT_EQ(reason(torus, handle), PatchReject::kNotGenusZero);
  EXPECT_EQ(reason(test::tetrahedron(), {0, 1, 2, 3}), PatchReject::kClosed);
  EXPECT_EQ(reason(test::non_manifold_edge(), {0, 1, 2}), PatchReject::kNonmanifoldEdge);
  EXPECT_EQ(reason(g, {0, 7}), PatchReject::kIsolatedTriangle);
  Surface flipped = test::grid(2);
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_EQ(reason(flipped, all_triangles(flipped)), PatchReject::kInconsistentOrientation);
  EXPECT_EQ(reason(g, {}), PatchReject::kEmpty);
  Surface repeated = test::grid(2);
  repeated.triangles.push_back({0, 0, 1});
  EXPECT_EQ(reason(repeated, all_triangles(repeated)), PatchReject::kDegenerateTriangle);
  PatchStats stats;
  stats.add(PatchReject::kNotGenusZero);
  EXPECT_EQ(stats.rejected[size_t(PatchReject::kNotGenusZero)], 1u);
  EXPECT_EQ(patch_reject_name(PatchReject::kNotGenusZero), "not_genus_zero");
}

// Random triangle soups (nonmanifold edges and fans everywhere, repeated and flipped
// triangles): extraction never fails or crashes, and whatever it calls valid is a disk.
TEST(PatchExtract, RandomSoupsGiveDisksOrReasons) {
  uint64_t state = 99;
  auto next = [&](uint32_t n) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t((state >> 33) % n);
  };
  int valid = 0;
  for (int round = 0; round < 30; ++round) {
    Surface s;
    for (int v = 0; v < 60; ++v) s.positions.push_back({next(100) / 10.0, next(100) / 10.0, next(10) / 10.0});
    for (int t = 0; t < 150; ++t) s.triangles.push_back({next(60), next(60), next(60)});
    const PatchContext ctx = make_patch_context(s);
    for (uint32_t k = 0; k < 5; ++k) {
      auto p = extract_patch(s, ctx, {next(150), 0.2, 0.2}, {.area = 5.0 + k});
      ASSERT_TRUE(p.ok()) << p.status().to_string();
      if (!p->valid()) continue;
      ++valid;
      EXPECT_TRUE(check_manifold(p->mesh.triangles, p->mesh.vertex_count()).is_disk());
      expect_ordered_loop(*p);
    }
  }
  EXPECT_GT(valid, 0);
}

TEST(PatchExtract, BadArgumentsAreErrors) {
  const Surface g = test::grid(4);
  EXPECT_FALSE(extract(g, {999, 0, 0}, {.area = 1}).ok());
  EXPECT_FALSE(extract(g, kCentre, {}).ok());
  const std::vector<uint8_t> short_list(3, 0);
  EXPECT_FALSE(extract(g, kCentre, {.area = 1}, short_list).ok());
  EXPECT_FALSE(patch_from_triangles(g, std::vector<uint32_t>{999}).ok());
  EXPECT_FALSE(extract_patch(g, make_patch_context(test::tetrahedron()), kCentre, {.area = 1}).ok());
}

TEST(PatchExtract, MaxTrianglesCapsGrowth) {
  const Surface s = test::lumpy_sphere(40, 80);
  auto p = extract(s, {3000, 0.3, 0.3}, {.area = 100.0, .max_triangles = 50});
  ASSERT_TRUE(p.ok());
  EXPECT_LE(p->triangle_ids.size(), 50u + 64u);  // plus at most one filled hole
}

// Patches all over a real mesh with an open boundary and thin parts (legs, ears, tail, where
// a 1%-area geodesic disk wraps around into an annulus: 45 of these 200 seeds without
// shrink_to_disk): every extraction yields a disk or a counted reason, almost all a disk.
TEST(PatchExtractCorpus, HorseGallopPatchesAreDisks) {
  Surface s;
  if (!test::read_obj(std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/0001.obj", s))
    GTEST_SKIP() << "no horse-gallop in ../shared";
  const PatchContext ctx = make_patch_context(s);
  const PatchOptions opt{.area = 0.01 * s.area()};
  PatchStats stats;
  double min_ratio = 1.0;
  for (uint32_t i = 0; i < 200; ++i) {
    auto p = extract_patch(s, ctx, {uint32_t((i * 7919u) % s.triangle_count()), 0.3, 0.3}, opt);
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    stats.add_patch(*p);
    if (p->valid()) {
      EXPECT_TRUE(check_manifold(p->mesh.triangles, p->mesh.vertex_count()).is_disk());
      min_ratio = std::min(min_ratio, p->area / opt.area);
    }
  }
  uint64_t rejected = 0;
  for (int r = 0; r < kPatchRejectCount; ++r) {
    if (stats.rejected[r])
      std::printf("rejected %s: %llu\n", std::string(patch_reject_name(PatchReject(r))).c_str(),
                  (unsigned long long)stats.rejected[r]);
    rejected += stats.rejected[r];
  }
  std::printf("%llu valid (%llu shrunk to a disk), smallest area %.2f of the request\n",
              (unsigned long long)stats.extracted, (unsigned long long)stats.shrunk, min_ratio);
  EXPECT_EQ(stats.extracted + rejected, 200u);
  EXPECT_GE(stats.extracted, 190u);
  // Shrinking keeps patches usable: none falls below a fifth of the requested area.
  EXPECT_GT(min_ratio, 0.2);
}

}  // namespace
}  // namespace mc::match
