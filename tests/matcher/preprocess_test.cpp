// Tests of matcher/preprocess (thesis ch. 2): welding, degenerate/duplicate/non-finite
// triangles, components and cleaning on synthetic meshes; manifold counts on the real corpus.
#include "matcher/preprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "tests/matcher/test_meshes.h"

namespace mc::match {
namespace {

using P3 = std::array<float, 3>;

std::vector<P3> floats(const Surface& s) {
  std::vector<P3> p;
  for (const Vec3& x : s.positions) p.push_back({float(x[0]), float(x[1]), float(x[2])});
  return p;
}

// Each triangle gets its own three vertices (a triangle soup).
void to_soup(const Surface& s, std::vector<P3>& pos, std::vector<Tri>& tris) {
  const std::vector<P3> p = floats(s);
  for (const Tri& t : s.triangles) {
    const uint32_t n = uint32_t(pos.size());
    for (uint32_t v : t) pos.push_back(p[v]);
    tris.push_back({n, n + 1, n + 2});
  }
}

TEST(Preprocess, WeldsTriangleSoupIntoClosedManifold) {
  std::vector<P3> pos;
  std::vector<Tri> tris;
  to_soup(test::tetrahedron(), pos, tris);
  auto r = preprocess(pos, tris);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->welded_vertices, 8u);
  EXPECT_EQ(r->surface.vertex_count(), 4u);
  EXPECT_EQ(r->surface.triangle_count(), 4u);
  ASSERT_EQ(r->components.size(), 1u);
  EXPECT_TRUE(r->components[0].is_closed_manifold());
  // vertex_map sends welded copies to one surface vertex with the same position.
  for (size_t v = 0; v < pos.size(); ++v) {
    const Vec3& q = r->surface.positions[r->vertex_map[v]];
    EXPECT_EQ(float(q[0]), pos[v][0]);
  }
}

TEST(Preprocess, NegativeZeroWeldsWithPositiveZero) {
  const std::vector<P3> pos = {{0, 0, 0}, {-0.0f, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Tri> tris = {{0, 2, 3}, {1, 3, 2}};
  auto r = preprocess(pos, tris);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->welded_vertices, 1u);
  EXPECT_EQ(r->duplicate_triangles, 1u);  // same vertex set, other orientation
}

TEST(Preprocess, DropsDegenerateDuplicateAndNonfiniteTriangles) {
  Surface s = test::tetrahedron();
  std::vector<P3> pos = floats(s);
  std::vector<Tri> tris = s.triangles;
  pos.push_back({2, 2, 2});  // 4: collinear with 0 = (1,1,1) and 5 = (3,3,3)
  pos.push_back({3, 3, 3});
  pos.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0});  // 6
  pos.push_back({std::numeric_limits<float>::infinity(), 0, 0});   // 7
  tris.push_back({0, 4, 5});  // zero area
  tris.push_back({1, 1, 2});  // repeated index
  tris.push_back({2, 1, 0});  // duplicate of {0, 1, 2}, reversed
  tris.push_back({1, 2, 0});  // duplicate, rotated
  tris.push_back({0, 1, 6});  // NaN
  tris.push_back({7, 1, 2});  // Inf
  auto r = preprocess(pos, tris);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->degenerate_triangles, 2u);
  EXPECT_EQ(r->duplicate_triangles, 2u);
  EXPECT_EQ(r->nonfinite_triangles, 2u);
  EXPECT_EQ(r->surface.triangle_count(), 4u);
  EXPECT_EQ(r->surface.vertex_count(), 4u);  // unreferenced vertices are not kept
  EXPECT_EQ(r->vertex_map[6], kNoVertex);
  EXPECT_EQ(r->source_triangle, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_TRUE(r->components[0].is_closed_manifold());
}

TEST(Preprocess, NearlyCollinearTriangleIsKept) {
  const std::vector<P3> pos = {{0, 0, 0}, {1, 0, 0}, {2, 1e-7f, 0}};
  const std::vector<Tri> tris = {{0, 1, 2}};
  auto r = preprocess(pos, tris);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->degenerate_triangles, 0u);
  EXPECT_EQ(r->surface.triangle_count(), 1u);
  EXPECT_EQ(r->components[0].isolated_triangles, 1u);
}

TEST(Preprocess, SplitsComponentsAndCleansSmallOnes) {
  Surface s = test::two_components();
  std::vector<P3> pos = floats(s);
  std::vector<Tri> tris = s.triangles;
  pos.push_back({10, 0, 0});
  pos.push_back({11, 0, 0});
  pos.push_back({10, 1, 0});
  tris.insert(tris.begin() + 2, Tri{8, 9, 10});  // a lone triangle between the tetrahedra
  auto all = preprocess(pos, tris);
  ASSERT_TRUE(all.ok());
  ASSERT_EQ(all->components.size(), 3u);
  EXPECT_EQ(all->triangle_component[2], 1u);  // numbered by first triangle
  EXPECT_EQ(all->components[1].isolated_triangles, 1u);
  EXPECT_EQ(all->components[1].boundary_loops, 1u);
  EXPECT_TRUE(all->components[0].is_closed_manifold());
  EXPECT_TRUE(all->components[2].is_closed_manifold());

  auto cleaned = preprocess(pos, tris, {.min_component_vertices = 4});
  ASSERT_TRUE(cleaned.ok());
  EXPECT_EQ(cleaned->removed_components, 1u);
  EXPECT_EQ(cleaned->removed_triangles, 1u);
  ASSERT_EQ(cleaned->components.size(), 2u);
  EXPECT_EQ(cleaned->surface.vertex_count(), 8u);
  for (size_t t = 0; t < cleaned->source_triangle.size(); ++t)
    EXPECT_NE(cleaned->source_triangle[t], 2u);
  EXPECT_EQ(cleaned->vertex_map[8], kNoVertex);
}

TEST(Preprocess, OutOfRangeIndexIsAnError) {
  const std::vector<P3> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Tri> tris = {{0, 1, 3}};
  auto r = preprocess(pos, tris);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(Preprocess, EmptyInputGivesEmptyResult) {
  auto r = preprocess({}, {});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r->components.empty());
  EXPECT_EQ(r->surface.vertex_count(), 0u);
}

// Random soups over few vertices (many repeats, duplicates, nonmanifold edges and fans):
// nothing crashes and every input triangle is accounted for exactly once.
TEST(Preprocess, RandomSoupsAreAccountedFor) {
  uint64_t state = 12345;
  auto next = [&](uint32_t n) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return uint32_t((state >> 33) % n);
  };
  for (int round = 0; round < 20; ++round) {
    std::vector<P3> pos(40);
    for (P3& p : pos) p = {float(next(5)), float(next(5)), float(next(3))};  // many equal
    pos[7] = {std::numeric_limits<float>::infinity(), 0, 0};
    std::vector<Tri> tris(500);
    for (Tri& t : tris) t = {next(40), next(40), next(40)};
    auto r = preprocess(pos, tris, {.min_component_vertices = uint32_t(round % 4)});
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r->surface.triangle_count() + r->nonfinite_triangles + r->degenerate_triangles +
                  r->duplicate_triangles + r->removed_triangles,
              tris.size());
    ASSERT_EQ(r->triangle_component.size(), r->surface.triangle_count());
    ASSERT_EQ(r->source_triangle.size(), r->surface.triangle_count());
    uint64_t in_components = 0;
    for (const ManifoldReport& c : r->components) in_components += c.triangles;
    EXPECT_EQ(in_components, r->surface.triangle_count());
    for (size_t t = 0; t < r->surface.triangle_count(); ++t) {
      ASSERT_LT(r->triangle_component[t], r->components.size());
      const Tri& in = tris[r->source_triangle[t]];
      for (int k = 0; k < 3; ++k) EXPECT_EQ(r->vertex_map[in[k]], r->surface.triangles[t][k]);
    }
  }
}

// A corpus frame as the float arrays preprocess() takes, read with the shared test reader.
bool read_obj(const std::filesystem::path& path, std::vector<P3>& pos, std::vector<Tri>& tris) {
  Surface s;
  if (!test::read_obj(path.string(), s)) return false;
  for (const Vec3& p : s.positions) pos.push_back({float(p.x()), float(p.y()), float(p.z())});
  tris = std::move(s.triangles);
  return true;
}

const std::filesystem::path kReal = std::filesystem::path(MC_SHARED_DIR) / "corpus" / "real";

TEST(PreprocessCorpus, TvmcCollisionIsClosedManifoldEveryFrame) {
  const auto dir = kReal / "tvmc-collision";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "no " << dir;
  int frames = 0;
  for (int f = 0; f < 60; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "mesh_%04d.obj", f);
    std::vector<P3> pos;
    std::vector<Tri> tris;
    ASSERT_TRUE(read_obj(dir / name, pos, tris)) << name;
    ++frames;
    auto r = preprocess(pos, tris);
    ASSERT_TRUE(r.ok()) << name;
    for (const ManifoldReport& c : r->components) EXPECT_TRUE(c.is_closed_manifold()) << name;
    if (f == 0) {
      EXPECT_EQ(r->components.size(), 2u);
    }
    if (f == 20) {
      EXPECT_EQ(r->components.size(), 1u);
    }
  }
  EXPECT_EQ(frames, 60);
}

TEST(PreprocessCorpus, HorseGallopHasNineteenBoundaryEdges) {
  std::vector<P3> pos;
  std::vector<Tri> tris;
  if (!read_obj(kReal / "horse-gallop" / "0001.obj", pos, tris)) GTEST_SKIP() << "no horse";
  auto r = preprocess(pos, tris);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->components.size(), 1u);
  const ManifoldReport& c = r->components[0];
  EXPECT_EQ(c.boundary_edges, 19u);
  EXPECT_EQ(c.vertices, 8431u);
  EXPECT_EQ(c.triangles, 16843u);
  EXPECT_EQ(c.edges, 25274u);
  EXPECT_EQ(c.euler_characteristic, 0);
  EXPECT_TRUE(c.is_manifold());
}

}  // namespace
}  // namespace mc::match
