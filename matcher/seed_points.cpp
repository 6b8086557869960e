// Seed point pairs (thesis §3.3, Figs. 3.6-3.8; §4.1's surface-point seeds). See
// seed_points.h for the method.
#include "matcher/seed_points.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

namespace mc::match {
namespace {

// Closest point to p on triangle abc as weights (u, v) of b and c (Ericson, "Real-Time
// Collision Detection", 2005, §5.1.5: Voronoi regions of the corners, edges and face).
std::pair<double, double> closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                              const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {0, 0};
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {d1 / (d1 - d3), 0};
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {0, d2 / (d2 - d6)};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {1 - w, w};
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) return {0, 0};  // degenerate triangle: its first corner
  return {vb / sum, vc / sum};
}

// Everything one mesh contributes: grid, descriptors, per shell voxel its anchor, curvature
// (NaN when unknown) and region.
struct Side {
  VoxelGrid grid;
  Descriptors descriptors;
  std::vector<VoxelAnchor> anchors;
  std::vector<double> curvature;
  std::vector<int> region;
  Status status;
};

Status process_side(const Surface& s, const SeedOptions& o, Side& out) {
  MC_ASSIGN_OR_RETURN(out.grid, voxelize(s, o.voxelize));
  GaborOptions gabor = o.gabor;
  gabor.threads = 1;
  MC_ASSIGN_OR_RETURN(out.descriptors, gabor_descriptors(out.grid, gabor));
  const CurvatureContext ctx = make_curvature_context(s);
  std::vector<double> cache;
  const size_t n = out.grid.shell.size();
  out.anchors.resize(n);
  out.curvature.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.region.resize(n);
  for (size_t i = 0; i < n; ++i) {
    out.anchors[i] = anchor_shell_voxel(s, out.grid, i);
    const std::optional<double> k =
        gaussian_curvature_at(ctx, out.anchors[i].point, o.curvature, cache);
    if (k) out.curvature[i] = *k;
    out.region[i] = voxel_region(out.grid, out.grid.shell[i], o.regions);
  }
  return Status();
}

void run_side(const Surface& s, const SeedOptions& o, Side& out) {
  try {
    out.status = process_side(s, o, out);
  } catch (const std::bad_alloc&) {
    out.status = limit_exceeded("seeds: out of memory");
  } catch (const std::exception& e) {
    out.status = internal_error(std::string("seeds: ") + e.what());
  }
}

// Shell indices per region whose |K| >= K_min.
std::vector<std::vector<uint32_t>> curved_by_region(const Side& side, int regions, double k_min) {
  std::vector<std::vector<uint32_t>> out(size_t(regions) * regions * regions);
  for (size_t i = 0; i < side.curvature.size(); ++i)
    if (std::abs(side.curvature[i]) >= k_min) out[size_t(side.region[i])].push_back(uint32_t(i));
  return out;
}

void match_regions(const Side& src, const Side& tgt, const SeedOptions& o, SeedResult& r) {
  const auto s_by = curved_by_region(src, o.regions, o.min_curvature);
  const auto t_by = curved_by_region(tgt, o.regions, o.min_curvature);
  for (size_t reg = 0; reg < s_by.size(); ++reg) {
    double best = std::numeric_limits<double>::infinity();
    uint32_t bs = 0, bt = 0;
    for (uint32_t i : s_by[reg])
      for (uint32_t j : t_by[reg]) {
        const double e = descriptor_distance(src.descriptors.of(i), tgt.descriptors.of(j));
        if (e < best) {
          best = e;
          bs = i;
          bt = j;
        }
      }
    if (!std::isfinite(best)) continue;
    SeedPair p;
    p.source_voxel = src.grid.shell[bs];
    p.target_voxel = tgt.grid.shell[bt];
    p.source = src.anchors[bs];
    p.target = tgt.anchors[bt];
    p.distance = best;
    p.source_curvature = src.curvature[bs];
    p.target_curvature = tgt.curvature[bt];
    p.region = int(reg);
    r.seeds.push_back(p);
  }
}

StatusOr<SeedResult> find_seeds_unguarded(const Surface& source, const Surface& target,
                                          const SeedOptions& options) {
  if (options.regions < 1 || options.regions > 64 || !(options.min_curvature >= 0.0))
    return invalid_argument("seeds: regions must be 1..64 and min_curvature >= 0");
  MC_RETURN_IF_ERROR(check_surface(source).with_context("seeds: source"));
  MC_RETURN_IF_ERROR(check_surface(target).with_context("seeds: target"));
  const auto [slo, shi] = used_bounds(source);
  const auto [tlo, thi] = used_bounds(target);
  const Vec3 extent = shi.cwiseMax(thi) - slo.cwiseMin(tlo);
  SeedOptions o = options;
  if (o.voxelize.voxel_size == 0.0 && o.voxelize.coarse_cells > 0)
    o.voxelize.voxel_size = extent.maxCoeff() / o.voxelize.coarse_cells;
  o.curvature.length_unit = extent.norm();
  Side src, tgt;
  if (o.threads >= 2) {
    std::thread worker;
    try {
      worker = std::thread([&] { run_side(target, o, tgt); });
    } catch (...) {
      run_side(target, o, tgt);
    }
    run_side(source, o, src);
    if (worker.joinable()) worker.join();
  } else {
    run_side(source, o, src);
    run_side(target, o, tgt);
  }
  MC_RETURN_IF_ERROR(src.status.with_context("source"));
  MC_RETURN_IF_ERROR(tgt.status.with_context("target"));
  SeedResult r;
  r.curvature_unit = o.curvature.length_unit;
  match_regions(src, tgt, o, r);
  r.source_grid = std::move(src.grid);
  r.target_grid = std::move(tgt.grid);
  r.source_descriptors = std::move(src.descriptors);
  r.target_descriptors = std::move(tgt.descriptors);
  return r;
}

}  // namespace

VoxelAnchor anchor_shell_voxel(const Surface& s, const VoxelGrid& g, size_t shell_index) {
  VoxelAnchor best;
  best.distance = std::numeric_limits<double>::infinity();
  double best_vertex = std::numeric_limits<double>::infinity();
  const Vec3 c = g.center(g.shell[shell_index]);
  const std::array<int, 3> at = g.coords(g.shell[shell_index]);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = at[0] + dx, y = at[1] + dy, z = at[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x >= g.dims[0] || y >= g.dims[1] || z >= g.dims[2])
          continue;
        const auto it = std::lower_bound(g.shell.begin(), g.shell.end(), uint32_t(g.index(x, y, z)));
        if (it == g.shell.end() || *it != g.index(x, y, z)) continue;
        for (uint32_t t : g.shell_triangles.of(size_t(it - g.shell.begin()))) {
          const auto [u, v] = closest_on_triangle(c, s.corner(t, 0), s.corner(t, 1), s.corner(t, 2));
          const SurfacePoint sp{t, u, v};
          const Vec3 q = s.point(sp);
          const double d = (q - c).norm();
          if (d < best.distance) {
            best.distance = d;
            best.point = sp;
            best.position = q;
          }
          for (uint32_t w : s.triangles[t]) {
            const double dv = (s.positions[w] - c).norm();
            if (dv < best_vertex) {
              best_vertex = dv;
              best.vertex = w;
            }
          }
        }
      }
  return best;
}

int voxel_region(const VoxelGrid& g, size_t v, int regions) {
  const std::array<int, 3> c = g.coords(v);
  int r[3];
  for (int a = 0; a < 3; ++a) {
    const int inner = std::max(1, g.dims[a] - 2 * g.padding);
    r[a] = std::clamp((c[size_t(a)] - g.padding) * regions / inner, 0, regions - 1);
  }
  return r[0] + regions * (r[1] + regions * r[2]);
}

StatusOr<SeedResult> find_seeds(const Surface& source, const Surface& target,
                                const SeedOptions& options) {
  try {
    return find_seeds_unguarded(source, target, options);
  } catch (const std::bad_alloc&) {
    return limit_exceeded("seeds: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("seeds: ") + e.what());
  }
}

}  // namespace mc::match
