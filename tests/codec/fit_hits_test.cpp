// Tests of codec/fit_hits: after every update, as the reused surface moves (a few vertices or
// all of them), loses triangles and takes them back, the hits are at the distances a full
// search finds, both ways, each on the triangle it names; a surface without area is refused.
#include "codec/fit_hits.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "tests/matcher/test_meshes.h"

namespace mc {
namespace {

using match::ClosestPointFinder;
using match::Surface;
using match::Vec3;

// The reused surface made of `reused` (reference triangles) at `positions` (per reference
// vertex), its vertices numbered in order of first use, as the planner's layout numbers them.
struct Reused {
  Surface surface;
  std::vector<uint32_t> vertex_ref, triangle_ref;
};

Reused reused_part(const Surface& reference, const std::vector<Vec3>& positions,
                   const std::vector<uint8_t>& reused) {
  Reused out;
  std::vector<uint32_t> slot(reference.vertex_count(), UINT32_MAX);
  for (uint32_t f = 0; f < reference.triangle_count(); ++f) {
    if (!reused[f]) continue;
    match::Tri t;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = reference.triangles[f][size_t(k)];
      if (slot[v] == UINT32_MAX) {
        slot[v] = uint32_t(out.vertex_ref.size());
        out.vertex_ref.push_back(v);
        out.surface.positions.push_back(positions[v]);
      }
      t[size_t(k)] = slot[v];
    }
    out.surface.triangles.push_back(t);
    out.triangle_ref.push_back(f);
  }
  return out;
}

// Every hit against a full search of the same surfaces.
void expect_as_full_search(const FitHits& hits, const Reused& a, const ClosestPointFinder& t_finder,
                           const char* step) {
  StatusOr<ClosestPointFinder> a_finder = ClosestPointFinder::build(a.surface);
  ASSERT_TRUE(a_finder.ok());
  ASSERT_EQ(hits.t_hits().size(), hits.t_points().size());
  for (size_t k = 0; k < hits.t_points().size(); ++k) {
    const Vec3& p = hits.t_points()[k];
    const ClosestPointFinder::Hit& hit = hits.t_hits()[k];
    EXPECT_NEAR(hit.distance, a_finder->closest(p).distance, 1e-12) << step << ", point " << k;
    ASSERT_LT(hit.triangle, a.surface.triangle_count());
    const match::Tri& t = a.surface.triangles[hit.triangle];
    const match::TriangleProjection pr = match::project_on_triangle(
        p, a.surface.positions[t[0]], a.surface.positions[t[1]], a.surface.positions[t[2]]);
    const Vec3 q =
        pr.point(a.surface.positions[t[0]], a.surface.positions[t[1]], a.surface.positions[t[2]]);
    EXPECT_NEAR((q - p).norm(), hit.distance, 1e-12) << step << ", point " << k;
  }
  const size_t n = a.surface.vertex_count();
  ASSERT_EQ(hits.a_hits().size(), n + a.surface.triangle_count());
  for (size_t i = 0; i < n; ++i)
    EXPECT_NEAR(hits.a_hits()[i].distance, t_finder.closest(a.surface.positions[i]).distance, 1e-12)
        << step << ", vertex " << i;
  for (size_t j = 0; j < a.surface.triangle_count(); ++j) {
    const match::Tri& t = a.surface.triangles[j];
    const Vec3 c =
        (a.surface.positions[t[0]] + a.surface.positions[t[1]] + a.surface.positions[t[2]]) / 3.0;
    EXPECT_NEAR(hits.a_hits()[n + j].distance, t_finder.closest(c).distance, 1e-12)
        << step << ", centroid " << j;
  }
}

TEST(FitHits, AsAFullSearchWhileTheSurfaceMovesShrinksAndGrows) {
  const Surface reference = match::test::lumpy_sphere(16, 32);
  Surface target = reference;  // the new frame: the reference a little larger
  for (Vec3& p : target.positions) p *= 1.01;
  StatusOr<ClosestPointFinder> t_finder = ClosestPointFinder::build(target);
  ASSERT_TRUE(t_finder.ok());
  std::vector<Vec3> t_points = target.positions;
  for (uint32_t f = 0; f < target.triangle_count(); ++f)
    t_points.push_back((target.corner(f, 0) + target.corner(f, 1) + target.corner(f, 2)) / 3.0);
  FitHits hits(reference.vertex_count(), reference.triangle_count(), t_points);

  std::vector<Vec3> positions = reference.positions;
  std::vector<uint8_t> reused(reference.triangle_count(), 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto step = [&](const char* name) {
    const Reused a = reused_part(reference, positions, reused);
    ASSERT_TRUE(hits.update(a.surface, a.vertex_ref, a.triangle_ref, *t_finder, 2)) << name;
    expect_as_full_search(hits, a, *t_finder, name);
  };
  step("first");
  step("unchanged");
  for (size_t v = 0; v < positions.size(); v += 7)  // a few vertices moved along their normals
    positions[v] *= 1.0 + 0.02 * unit(rng);
  step("a few moved");
  for (uint32_t f = 0; f < reused.size(); ++f)  // a band of the surface dropped
    if (reference.corner(f, 0).z() > 0.3) reused[f] = 0;
  step("dropped");
  for (size_t v = 0; v < positions.size(); v += 3) positions[v] *= 1.0 + 0.02 * unit(rng);
  step("moved again");
  std::fill(reused.begin(), reused.end(), 1);  // back, its vertices where they were left
  step("taken back");
  for (Vec3& p : positions) p += 0.01 * Vec3(unit(rng), unit(rng), unit(rng));
  step("all moved");
}

TEST(FitHits, RefusesASurfaceWithoutArea) {
  const Surface reference = match::test::lumpy_sphere(8, 16);
  StatusOr<ClosestPointFinder> t_finder = ClosestPointFinder::build(reference);
  ASSERT_TRUE(t_finder.ok());
  FitHits hits(reference.vertex_count(), reference.triangle_count(), reference.positions);
  std::vector<Vec3> flat(reference.vertex_count(), Vec3(0.5, 0.5, 0.5));
  const Reused a =
      reused_part(reference, flat, std::vector<uint8_t>(reference.triangle_count(), 1));
  EXPECT_FALSE(hits.update(a.surface, a.vertex_ref, a.triangle_ref, *t_finder, 1));
  // The refusal leaves nothing behind: the real surface is searched in full afterwards.
  const Reused b = reused_part(reference, reference.positions,
                               std::vector<uint8_t>(reference.triangle_count(), 1));
  ASSERT_TRUE(hits.update(b.surface, b.vertex_ref, b.triangle_ref, *t_finder, 1));
  expect_as_full_search(hits, b, *t_finder, "after the refusal");
}

}  // namespace
}  // namespace mc
