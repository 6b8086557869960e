// Tests of the seam's topology checks in codec/seam_zipper: pinched vertices (more than one fan
// at a vertex) on closed and open meshes, whatever the triangle order and vertex numbering,
// and irregular edges; and of zip_seam's fan over a bulge of the reused boundary.
#include "codec/seam_zipper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <unordered_set>
#include <vector>

#include "matcher/surface.h"

namespace mc {
namespace {

std::vector<Triangle> tetrahedron(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  return {{a, c, b}, {a, b, d}, {a, d, c}, {b, c, d}};
}

// An open (n x n)-cell grid of two triangles a cell: every border vertex has one open fan.
std::vector<Triangle> open_grid(uint32_t n) {
  std::vector<Triangle> out;
  auto id = [n](uint32_t i, uint32_t j) { return j * (n + 1) + i; };
  for (uint32_t j = 0; j < n; ++j)
    for (uint32_t i = 0; i < n; ++i) {
      out.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      out.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return out;
}

TEST(PinchedVertices, NoneOnAClosedMesh) {
  EXPECT_TRUE(pinched_vertices(tetrahedron(0, 1, 2, 3)).empty());
  EXPECT_TRUE(irregular_edge_vertices(tetrahedron(0, 1, 2, 3)).empty());
}

// A boundary vertex's one open fan is not a pinch, in any triangle order and numbering (the
// fan was once walked from wherever a hash map began, so a border vertex could be reported
// or not depending on the library).
TEST(PinchedVertices, NoneOnAnOpenGridInAnyOrder) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Triangle> tris = open_grid(4);
    std::shuffle(tris.begin(), tris.end(), rng);
    std::vector<uint32_t> relabel(25);
    std::iota(relabel.begin(), relabel.end(), 0u);
    std::shuffle(relabel.begin(), relabel.end(), rng);
    for (Triangle& t : tris)
      for (uint32_t& v : t) v = relabel[v];
    EXPECT_TRUE(pinched_vertices(tris).empty()) << "trial " << trial;
  }
}

TEST(PinchedVertices, TwoClosedSheetsTouchingAtAVertex) {
  std::vector<Triangle> tris = tetrahedron(0, 1, 2, 3);
  const std::vector<Triangle> other = tetrahedron(0, 4, 5, 6);
  tris.insert(tris.end(), other.begin(), other.end());
  EXPECT_EQ(pinched_vertices(tris), std::vector<uint32_t>{0});
  // Vertex ids far apart (the seam check tags reused vertices with the high bit).
  for (Triangle& t : tris)
    for (uint32_t& v : t)
      if (v != 0) v |= 0x80000000u;
  EXPECT_EQ(pinched_vertices(tris), std::vector<uint32_t>{0});
}

TEST(PinchedVertices, TwoOpenFansTouchingAtAVertex) {
  // Two triangles that share only vertex 0, and a third that makes one of them a two-triangle
  // fan: still two fans at 0.
  const std::vector<Triangle> tris = {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}};
  EXPECT_EQ(pinched_vertices(tris), std::vector<uint32_t>{0});
  // Joined by a triangle between them, the fans become one.
  const std::vector<Triangle> joined = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
  EXPECT_TRUE(pinched_vertices(joined).empty());
}

TEST(IrregularEdges, OpenAndDoubledEdges) {
  // An open grid's border edges are used once.
  const std::vector<uint32_t> border = irregular_edge_vertices(open_grid(1));
  EXPECT_EQ(border, (std::vector<uint32_t>{0, 1, 2, 3}));
  // A closed mesh with one triangle repeated: its directed edges are used twice.
  std::vector<Triangle> tris = tetrahedron(0, 1, 2, 3);
  tris.push_back(tris[3]);
  EXPECT_EQ(irregular_edge_vertices(tris), (std::vector<uint32_t>{1, 2, 3}));
}

// A planar frame (a grid of unit cells over [-3, 3]^2, z = 0) whose central square [-1, 1]^2 is
// reused, with one more reused triangle poking out across the cell edge from (1, 0) to (1, 1)
// to (1.3, 0.5). The remainder (every other cell) meets the reused square edge for edge, but
// its edge (1, 1) -> (1, 0) snaps onto a chord of the reused loop, whose path runs out over the
// poke. The gap polygon between them lies over the poking triangle; filled, it faced the other
// way (a fold; spec/MATCHING.md "Folds"). The remainder triangle becomes a fan over the poke
// instead: every seam triangle faces up, no fill is left, and the frame is closed.
TEST(ZipSeam, RemainderFansOverABulgeOfTheReusedBoundary) {
  match::Surface frame;
  auto grid_id = [](int i, int j) { return uint32_t((j + 3) * 7 + (i + 3)); };
  for (int j = -3; j <= 3; ++j)
    for (int i = -3; i <= 3; ++i) frame.positions.push_back(match::Vec3(i, j, 0));
  std::vector<uint8_t> in_remainder;
  for (int j = -3; j < 3; ++j)
    for (int i = -3; i < 3; ++i) {
      const bool reused = i >= -1 && i < 1 && j >= -1 && j < 1;
      frame.triangles.push_back({grid_id(i, j), grid_id(i + 1, j), grid_id(i + 1, j + 1)});
      frame.triangles.push_back({grid_id(i, j), grid_id(i + 1, j + 1), grid_id(i, j + 1)});
      in_remainder.insert(in_remainder.end(), 2, reused ? 0 : 1);
    }
  // The reused region: the central 3 x 3 vertices (canonical k = (j + 1) * 3 + (i + 1)), then
  // the poke's tip.
  Mesh reused;
  auto reused_id = [](int i, int j) { return uint32_t((j + 1) * 3 + (i + 1)); };
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) reused.positions.push_back({float(i), float(j), 0.0f});
  reused.positions.push_back({1.3f, 0.5f, 0.0f});
  const uint32_t tip = 9;
  for (int j = -1; j < 1; ++j)
    for (int i = -1; i < 1; ++i) {
      reused.triangles.push_back({reused_id(i, j), reused_id(i + 1, j), reused_id(i + 1, j + 1)});
      reused.triangles.push_back({reused_id(i, j), reused_id(i + 1, j + 1), reused_id(i, j + 1)});
    }
  reused.triangles.push_back({reused_id(1, 0), tip, reused_id(1, 1)});

  const match::Adjacency vertex_triangles = match::vertex_triangles(frame);
  std::unordered_set<uint64_t> directed;
  for (const match::Tri& t : frame.triangles)
    for (int k = 0; k < 3; ++k)
      directed.insert((uint64_t(t[size_t(k)]) << 32) | t[size_t((k + 1) % 3)]);
  const std::unordered_set<uint32_t> pinched;
  const SeamInput in{
      reused, frame, vertex_triangles, in_remainder, directed, pinched, [&](const match::Vec3&) {
        return reused.triangles[0];
      }};
  Seam seam;
  ASSERT_TRUE(zip_seam(in, seam)) << seam.failure;
  EXPECT_TRUE(seam.fill.empty());
  EXPECT_TRUE(seam_conflicts(in, seam).empty());
  auto at = [&](uint32_t key) {
    if (key & kReusedBit) {
      const Vec3f& p = reused.positions[key & ~kReusedBit];
      return match::Vec3(p[0], p[1], p[2]);
    }
    return frame.positions[key];
  };
  bool fanned = false;
  std::vector<match::Tri> seam_triangles = seam.remainder;
  seam_triangles.insert(seam_triangles.end(), seam.fill.begin(), seam.fill.end());
  for (const match::Tri& t : seam_triangles) {
    const match::Vec3 n = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
    EXPECT_GT(n.z(), 0.0) << t[0] << " " << t[1] << " " << t[2];
    for (uint32_t c : t) fanned |= c == (tip | kReusedBit);
  }
  EXPECT_TRUE(fanned);  // the poke's tip is a corner of the remainder
}

}  // namespace
}  // namespace mc
