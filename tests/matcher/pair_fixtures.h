// Aligned parametrization pairs for the map and error tests (thesis §4.2-4.3): a source
// height-field grid nested inside a larger target grid, the target flattened with
// parameterize() and the source placed in the target's uv through their common xy domain,
// so that the pair is aligned without running the Laplacian stage.
#pragma once

#include <gtest/gtest.h>

#include <functional>

#include "matcher/parameterize.h"
#include "matcher/patch_map.h"
#include "tests/matcher/disk_meshes.h"

namespace mc::match::test {

struct PairFixture {
  Surface source, target;
  std::vector<Vec2> source_uv, target_uv;
};

// Target uv coordinate of each xy point, through the target's own xy triangulation.
inline std::vector<Vec2> uv_through_xy(const Surface& target, const std::vector<Vec2>& target_uv,
                                       const Surface& points) {
  std::vector<Vec2> xy;
  for (const Vec3& p : target.positions) xy.push_back(p.head<2>());
  const TriangleGrid grid(xy, target.triangles);
  std::vector<Vec2> out;
  for (const Vec3& p : points.positions) {
    const auto sp = grid.locate(p.head<2>());
    EXPECT_TRUE(sp.has_value());
    const Tri& t = target.triangles[sp ? sp->triangle : 0];
    out.push_back(sp ? Vec2((1 - sp->u - sp->v) * target_uv[t[0]] + sp->u * target_uv[t[1]] +
                            sp->v * target_uv[t[2]])
                     : Vec2::Zero());
  }
  return out;
}

// Source: ns x ns grid over [0,1]^2; target: nt x nt grid over [-margin, 1+margin]^2.
inline PairFixture nested_grids(int ns, int nt, const std::function<double(double, double)>& hs,
                                const std::function<double(double, double)>& ht,
                                double margin = 0.1) {
  PairFixture f;
  f.source = grid_patch(ns, 1.0, hs);
  f.target = grid_patch(nt, 1.0 + 2 * margin, ht, -margin, -margin);
  auto p = parameterize(f.target);
  EXPECT_TRUE(p.ok()) << p.status().to_string();
  if (p.ok()) f.target_uv = p->uv;
  f.source_uv = uv_through_xy(f.target, f.target_uv, f.source);
  return f;
}

}  // namespace mc::match::test
