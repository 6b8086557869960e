// Tests of codec/region_flood.h: the flood spreads each seed's label breadth first from corner
// to corner of the reused triangles, ties going to the earlier seed; it does not cross
// triangles that are not reused or reach a piece without a seed; and each triangle takes the
// label of a seed fewest steps away, whatever the triangles' order.
#include "codec/region_flood.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

// A strip of n triangles, triangle i sharing an edge with i + 1.
std::vector<Triangle> strip(uint32_t n) {
  std::vector<Triangle> out;
  for (uint32_t i = 0; i < n; ++i) out.push_back({i, i + 1, i + 2});
  return out;
}

TEST(RegionFlood, SeedsShareAStripAndTiesGoToTheEarlierSeed) {
  const std::vector<uint32_t> all(7, 1);
  const std::vector<RegionSeed> seeds{{0, 1}, {6, 2}};
  size_t unreached = 9;
  EXPECT_EQ(flood_labels(strip(7), 9, all, seeds, &unreached),
            (std::vector<uint32_t>{1, 1, 1, 1, 2, 2, 2}));
  EXPECT_EQ(unreached, 0u);
  const std::vector<RegionSeed> swapped{{6, 2}, {0, 1}};
  EXPECT_EQ(flood_labels(strip(7), 9, all, swapped), (std::vector<uint32_t>{1, 1, 1, 2, 2, 2, 2}));
  EXPECT_EQ(flood_labels(strip(6), 8, std::vector<uint32_t>(6, 1),
                         std::vector<RegionSeed>{{0, 1}, {5, 2}}),
            (std::vector<uint32_t>{1, 1, 1, 2, 2, 2}));
  // Corners past the vertex count spread nothing: the seed alone.
  EXPECT_EQ(flood_labels(strip(7), 0, all, seeds), (std::vector<uint32_t>{1, 0, 0, 0, 0, 0, 2}));
  // A second seed on a triangle already labelled is skipped.
  EXPECT_EQ(flood_labels(strip(3), 5, std::vector<uint32_t>(3, 1),
                         std::vector<RegionSeed>{{1, 1}, {1, 2}}),
            (std::vector<uint32_t>{1, 1, 1}));
}

TEST(RegionFlood, StopsAtTrianglesNotReusedAndCountsWhatNoSeedReaches) {
  std::vector<uint32_t> reused(7, 1);
  reused[3] = 0;  // triangles 2 and 4 still share vertex 4
  size_t unreached = 9;
  EXPECT_EQ(flood_labels(strip(7), 9, reused, std::vector<RegionSeed>{{1, 4}}, &unreached),
            (std::vector<uint32_t>{4, 4, 4, 0, 4, 4, 4}));
  EXPECT_EQ(unreached, 0u);
  reused[4] = 0;
  EXPECT_EQ(flood_labels(strip(7), 9, reused, std::vector<RegionSeed>{{1, 4}}, &unreached),
            (std::vector<uint32_t>{4, 4, 4, 0, 0, 0, 0}));
  EXPECT_EQ(unreached, 2u);
  // A seed on a triangle that is not reused, past the end, or of label 0 starts nothing.
  EXPECT_EQ(flood_labels(strip(7), 9, reused, std::vector<RegionSeed>{{0, 0}, {1, 2}}),
            (std::vector<uint32_t>{2, 2, 2, 0, 0, 0, 0}));
  EXPECT_EQ(flood_labels(strip(7), 9, reused, std::vector<RegionSeed>{{3, 1}, {9, 2}}, &unreached),
            std::vector<uint32_t>(7, 0));
  EXPECT_EQ(unreached, 5u);
}

TEST(RegionFlood, CrossesAVertexAloneButNotAGap) {
  // Two fans that meet at vertex 0 only, and a triangle apart.
  const std::vector<Triangle> t{{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 6}, {7, 8, 9}};
  size_t unreached = 0;
  EXPECT_EQ(
      flood_labels(t, 10, std::vector<uint32_t>(5, 1), std::vector<RegionSeed>{{1, 3}}, &unreached),
      (std::vector<uint32_t>{3, 3, 3, 3, 0}));
  EXPECT_EQ(unreached, 1u);
}

// Each triangle's label is that of a seed the fewest steps away (a step: to a triangle that
// shares a corner), whatever order the triangles come in: the flood of a shuffled grid is the
// shuffled flood.
TEST(RegionFlood, LabelsFollowTheBreadthFirstDistanceInAnyTriangleOrder) {
  const std::vector<Triangle> g = test::quad_grid(20, 12);
  const std::vector<uint32_t> all(g.size(), 1);
  const std::vector<RegionSeed> seeds{{5, 1}, {200, 2}, {401, 3}};
  const std::vector<uint32_t> labels = flood_labels(g, 21 * 13, all, seeds);
  // Breadth-first distances from each seed alone.
  std::vector<std::vector<uint32_t>> dist;
  for (const RegionSeed& s : seeds) {
    std::vector<uint32_t> d(g.size(), UINT32_MAX);
    std::vector<uint32_t> queue{s.triangle};
    d[s.triangle] = 0;
    for (size_t h = 0; h < queue.size(); ++h)
      for (uint32_t f = 0; f < g.size(); ++f) {
        if (d[f] != UINT32_MAX) continue;
        int shared = 0;
        for (uint32_t a : g[queue[h]]) shared += int(std::count(g[f].begin(), g[f].end(), a));
        if (shared >= 1) d[f] = d[queue[h]] + 1, queue.push_back(f);
      }
    dist.push_back(std::move(d));
  }
  for (uint32_t f = 0; f < g.size(); ++f) {
    const uint32_t mine = dist[labels[f] - 1][f];
    for (const auto& d : dist) EXPECT_LE(mine, d[f]) << "triangle " << f;
  }
  std::vector<uint32_t> order(g.size());
  std::iota(order.begin(), order.end(), 0u);
  std::mt19937 rng(5);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<Triangle> shuffled(g.size());
  std::vector<uint32_t> at(g.size());  // old triangle -> new position
  for (uint32_t i = 0; i < g.size(); ++i) shuffled[i] = g[order[i]], at[order[i]] = i;
  std::vector<RegionSeed> moved;
  for (const RegionSeed& s : seeds) moved.push_back({at[s.triangle], s.label});
  const std::vector<uint32_t> again = flood_labels(shuffled, 21 * 13, all, moved);
  for (uint32_t f = 0; f < g.size(); ++f) {
    // Ties may break the other way in another order; the distance may not.
    const uint32_t l = again[at[f]];
    EXPECT_EQ(dist[l - 1][f], dist[labels[f] - 1][f]) << "triangle " << f;
  }
}

}  // namespace
}  // namespace mc
