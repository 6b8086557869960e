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
// Only voxels whose centre lies within `near` of the surface take part, so that compared
// descriptors see the surface at the same offset from their centre.
std::vector<std::vector<uint32_t>> curved_by_region(const Side& side, int regions, double k_min,
                                                    double near) {
  std::vector<std::vector<uint32_t>> out(size_t(regions) * regions * regions);
  for (size_t i = 0; i < side.curvature.size(); ++i)
    if (std::abs(side.curvature[i]) >= k_min && side.anchors[i].distance <= near)
      out[size_t(side.region[i])].push_back(uint32_t(i));
  return out;
}

// Weight of each spectrum entry: one over its mean on both shells, so that every entry of A
// counts alike in E whatever its typical size.
std::vector<float> entry_weights(const Descriptors& a, const Descriptors& b) {
  std::vector<double> sum(a.width(), 0.0);
  for (const Descriptors* d : {&a, &b})
    for (size_t i = 0; i < d->size(); ++i)
      for (size_t k = 0; k < d->width(); ++k) sum[k] += d->of(i)[k];
  std::vector<float> w(a.width(), 1.0f);
  const double n = double(a.size() + b.size());
  for (size_t k = 0; k < w.size(); ++k)
    if (sum[k] > 0.0) w[k] = float(n / sum[k]);
  return w;
}

double weighted_distance(std::span<const float> a, std::span<const float> b,
                         std::span<const float> w) {
  double e = 0.0;
  for (size_t k = 0; k < w.size(); ++k) e += w[k] * std::abs(a[k] - b[k]);
  return e;
}

// Target candidates for a source region: the curved target voxels of the regions within
// `margin` regions of it (margin 0: the same region, as in the thesis).
std::vector<uint32_t> search_set(const std::vector<std::vector<uint32_t>>& by, int region,
                                 int regions, int margin) {
  const int rx = region % regions, ry = (region / regions) % regions, rz = region / (regions * regions);
  std::vector<uint32_t> out;
  for (int z = std::max(0, rz - margin); z <= std::min(regions - 1, rz + margin); ++z)
    for (int y = std::max(0, ry - margin); y <= std::min(regions - 1, ry + margin); ++y)
      for (int x = std::max(0, rx - margin); x <= std::min(regions - 1, rx + margin); ++x) {
        const auto& v = by[size_t(x + regions * (y + regions * z))];
        out.insert(out.end(), v.begin(), v.end());
      }
  std::sort(out.begin(), out.end());
  return out;
}

struct Candidate {
  uint32_t source = 0, target = 0;
  double distance = std::numeric_limits<double>::infinity();
  double ratio = std::numeric_limits<double>::infinity();
};

// Best target of source voxel i, and the ratio of its E to the best E among targets farther
// than `exclusion` from it (Lowe's distinctiveness test: a source voxel whose look-alikes are
// spread over the target is no seed).
Candidate best_target(const Side& src, const Side& tgt, uint32_t i,
                      const std::vector<uint32_t>& targets, double exclusion,
                      std::span<const float> w) {
  Candidate c;
  c.source = i;
  for (uint32_t j : targets) {
    const double e = weighted_distance(src.descriptors.of(i), tgt.descriptors.of(j), w);
    if (e < c.distance) {
      c.distance = e;
      c.target = j;
    }
  }
  if (!std::isfinite(c.distance)) return c;
  const Vec3 at = tgt.grid.center(tgt.grid.shell[c.target]);
  double second = std::numeric_limits<double>::infinity();
  for (uint32_t j : targets) {
    if ((tgt.grid.center(tgt.grid.shell[j]) - at).norm() <= exclusion) continue;
    second = std::min(second, weighted_distance(src.descriptors.of(i), tgt.descriptors.of(j), w));
  }
  c.ratio = std::isfinite(second) && second > 0 ? c.distance / second : 0.0;
  return c;
}

SeedPair make_pair(const Side& src, const Side& tgt, const Candidate& c, int region) {
  SeedPair p;
  p.source_voxel = src.grid.shell[c.source];
  p.target_voxel = tgt.grid.shell[c.target];
  p.source = src.anchors[c.source];
  p.target = tgt.anchors[c.target];
  p.distance = c.distance;
  p.source_curvature = src.curvature[c.source];
  p.target_curvature = tgt.curvature[c.target];
  p.region = region;
  return p;
}

// The most distinctive candidates of one region, at most `keep`, best first.
std::vector<Candidate> region_candidates(const Side& src, const Side& tgt,
                                         const std::vector<uint32_t>& sources,
                                         const std::vector<uint32_t>& targets,
                                         const SeedOptions& o, std::span<const float> w) {
  const double exclusion = o.exclusion_voxels * tgt.grid.voxel_size;
  std::vector<Candidate> out;
  for (uint32_t i : sources) {
    const Candidate c = best_target(src, tgt, i, targets, exclusion, w);
    if (std::isfinite(c.distance) && c.ratio <= o.max_ratio) out.push_back(c);
  }
  const bool by_ratio = o.max_ratio < 1.0;
  std::sort(out.begin(), out.end(), [by_ratio](const Candidate& x, const Candidate& y) {
    if (by_ratio && x.ratio != y.ratio) return x.ratio < y.ratio;
    if (x.distance != y.distance) return x.distance < y.distance;
    return x.source < y.source;
  });
  if (out.size() > size_t(std::max(1, o.candidates_per_region)))
    out.resize(size_t(std::max(1, o.candidates_per_region)));
  return out;
}

// Pairwise distance consistency (as in Leordeanu & Hebert, "A spectral technique for
// correspondence problems using pairwise constraints", ICCV 2005, solved greedily): two
// candidates agree when their source-source and target-target distances differ by at most
// `tolerance`. Starting from the candidate that agrees with the most others, candidates join
// in order of agreement if they agree with every member; returns the members.
std::vector<size_t> consistent_set(const Side& src, const Side& tgt,
                                   const std::vector<Candidate>& all, double tolerance) {
  const size_t n = all.size();
  std::vector<uint8_t> agree(n * n, 0);
  std::vector<int> votes(n, 0);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const double ds = (src.anchors[all[i].source].position - src.anchors[all[j].source].position).norm();
      const double dt = (tgt.anchors[all[i].target].position - tgt.anchors[all[j].target].position).norm();
      if (std::abs(ds - dt) > tolerance) continue;
      agree[i * n + j] = agree[j * n + i] = 1;
      ++votes[i];
      ++votes[j];
    }
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return votes[a] > votes[b]; });
  std::vector<size_t> members;
  for (size_t c : order) {
    bool ok = true;
    for (size_t m : members) ok = ok && agree[c * n + m];
    if (ok) members.push_back(c);
  }
  return members;
}

void match_regions(const Side& src, const Side& tgt, const SeedOptions& o, SeedResult& r) {
  const double near = o.near_surface_voxels * src.grid.voxel_size;
  const auto s_by = curved_by_region(src, o.regions, o.min_curvature, near);
  const auto t_by = curved_by_region(tgt, o.regions, o.min_curvature, near);
  const std::vector<float> w = entry_weights(src.descriptors, tgt.descriptors);
  // Regions are independent: with threads >= 2 a second thread takes every other region;
  // the results are joined in region order, so they do not depend on the thread count.
  std::vector<std::vector<Candidate>> per_region(s_by.size());
  auto work = [&](size_t first, size_t step) {
    for (size_t reg = first; reg < s_by.size(); reg += step) {
      if (s_by[reg].empty()) continue;
      const auto targets = search_set(t_by, int(reg), o.regions, o.search_margin);
      per_region[reg] = region_candidates(src, tgt, s_by[reg], targets, o, w);
    }
  };
  std::thread helper;
  if (o.threads >= 2) {
    try {
      helper = std::thread(work, size_t(1), size_t(2));
    } catch (...) {  // no thread available: this thread does all regions
    }
  }
  if (helper.joinable()) {
    work(0, 2);
    helper.join();
  } else {
    work(0, 1);
  }
  std::vector<Candidate> all;
  std::vector<int> region_of;
  for (size_t reg = 0; reg < per_region.size(); ++reg)
    for (const Candidate& c : per_region[reg]) {
      all.push_back(c);
      region_of.push_back(int(reg));
    }
  std::vector<size_t> keep;
  if (o.consistency_voxels > 0.0) {
    keep = consistent_set(src, tgt, all, o.consistency_voxels * src.grid.voxel_size);
    std::sort(keep.begin(), keep.end());
  } else {
    for (size_t i = 0; i < all.size(); ++i) keep.push_back(i);
  }
  // One seed per region: its first kept candidate (candidates are in order of preference).
  int last = -1;
  for (size_t i : keep) {
    if (region_of[i] == last) continue;
    last = region_of[i];
    r.seeds.push_back(make_pair(src, tgt, all[i], region_of[i]));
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
          const TriangleProjection proj =
              project_on_triangle(c, s.corner(t, 0), s.corner(t, 1), s.corner(t, 2));
          const SurfacePoint sp{t, proj.u, proj.v};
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
