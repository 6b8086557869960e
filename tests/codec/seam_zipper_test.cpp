// Tests of the seam's topology checks in codec/seam_zipper: pinched vertices (more than one fan
// at a vertex) on closed and open meshes, whatever the triangle order and vertex numbering,
// and irregular edges.
#include "codec/seam_zipper.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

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

}  // namespace
}  // namespace mc
