// Patch extraction and validation (thesis §4.1, criteria list; disk requirement of §4.2);
// see patch_extract.h. Dijkstra (1959) geodesic growth, then local trimming, then the
// manifold checks of matcher/manifold.h.
#include "matcher/patch_extract.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <string>
#include <unordered_map>

#include "matcher/manifold.h"

namespace mc::match {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

// A parent-indexed map (vertex or triangle -> value, kNone when unset) whose reset costs only
// the entries set since: the probes of one extraction share it instead of hashing.
class ScratchMap {
 public:
  explicit ScratchMap(size_t n) : value_(n, kNone) {}
  uint32_t get(uint32_t k) const { return value_[k]; }
  bool has(uint32_t k) const { return value_[k] != kNone; }
  void set(uint32_t k, uint32_t v) {
    if (value_[k] == kNone) touched_.push_back(k);
    value_[k] = v;
  }
  void clear() {
    for (uint32_t k : touched_) value_[k] = kNone;
    touched_.clear();
  }

 private:
  std::vector<uint32_t> value_;
  std::vector<uint32_t> touched_;
};

// Geodesic growth state over the parent (dense arrays: O(V + F) per extraction).
struct Growth {
  std::vector<double> distance;       // per parent vertex
  std::vector<uint8_t> settled;       // per parent vertex
  std::vector<uint8_t> corners_done;  // per parent triangle: settled corners
  std::vector<uint32_t> triangles;    // in order of inclusion
  double area = 0.0;
};

bool usable(std::span<const uint8_t> excluded, uint32_t t) {
  return excluded.empty() || !excluded[t];
}

Growth grow(const Surface& parent, const PatchContext& ctx, const SurfacePoint& seed,
            const PatchOptions& opt, std::span<const uint8_t> excluded) {
  Growth g;
  g.distance.assign(parent.vertex_count(), INFINITY);
  g.settled.assign(parent.vertex_count(), 0);
  g.corners_done.assign(parent.triangle_count(), 0);
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  const Vec3 s = parent.point(seed);
  for (uint32_t v : parent.triangles[seed.triangle]) {
    g.distance[v] = (parent.positions[v] - s).norm();
    heap.push({g.distance[v], v});
  }
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (g.settled[v] || d > g.distance[v]) continue;
    if (opt.radius > 0.0 && d > opt.radius) break;
    g.settled[v] = 1;
    for (uint32_t t : ctx.vertex_triangles.of(v)) {
      if (!usable(excluded, t)) continue;
      if (++g.corners_done[t] == 3) {
        g.triangles.push_back(t);
        g.area += parent.triangle_area(t);
      }
      for (uint32_t w : parent.triangles[t]) {
        const double nd = d + (parent.positions[w] - parent.positions[v]).norm();
        if (!g.settled[w] && nd < g.distance[w]) {
          g.distance[w] = nd;
          heap.push({nd, w});
        }
      }
    }
    if (opt.area > 0.0 && g.area >= opt.area) break;
    if (g.triangles.size() >= opt.max_triangles) break;
  }
  return g;
}

// The parent triangles sharing edge (a, b) with t.
template <typename F>
void for_edge_neighbours(const Surface& parent, const PatchContext& ctx, uint32_t t, uint32_t a,
                         uint32_t b, F&& f) {
  for (uint32_t u : ctx.vertex_triangles.of(a)) {
    if (u == t) continue;
    const Tri& tu = parent.triangles[u];
    if (tu[0] == b || tu[1] == b || tu[2] == b) f(u);
  }
}

// Fills enclosed holes: parent regions of at most max_hole_triangles usable triangles,
// bounded by patch triangles only (no parent boundary, no excluded triangle on the way).
// `state` (per parent triangle, cleared on return): 1 patch, 2 outside, 3 filled.
uint32_t fill_holes(const Surface& parent, const PatchContext& ctx,
                    std::span<const uint8_t> excluded, uint32_t limit,
                    std::vector<uint32_t>& tris, ScratchMap& state) {
  for (uint32_t t : tris) state.set(t, 1);
  uint32_t holes = 0;
  const size_t original = tris.size();
  for (size_t i = 0; i < original; ++i) {
    const Tri& tri = parent.triangles[tris[i]];
    for (int k = 0; k < 3; ++k) {
      for_edge_neighbours(parent, ctx, tris[i], tri[k], tri[(k + 1) % 3], [&](uint32_t start) {
        if (state.has(start)) return;
        std::vector<uint32_t> region{start};
        state.set(start, 2);
        bool enclosed = usable(excluded, start);
        for (size_t r = 0; r < region.size() && enclosed; ++r) {
          const uint32_t t = region[r];
          const Tri& rt = parent.triangles[t];
          for (int e = 0; e < 3 && enclosed; ++e) {
            int neighbours = 0;
            for_edge_neighbours(parent, ctx, t, rt[e], rt[(e + 1) % 3], [&](uint32_t u) {
              ++neighbours;
              if (state.has(u)) {
                if (state.get(u) == 2 && std::find(region.begin(), region.end(), u) == region.end())
                  enclosed = false;
                return;
              }
              if (!usable(excluded, u) || region.size() >= limit) {
                enclosed = false;
                return;
              }
              state.set(u, 2);
              region.push_back(u);
            });
            if (neighbours == 0) enclosed = false;  // the parent's own boundary
          }
        }
        if (!enclosed) return;
        ++holes;
        for (uint32_t u : region) {
          state.set(u, 3);
          tris.push_back(u);
        }
      });
    }
  }
  state.clear();
  return holes;
}

// local_patch with caller-owned scratch maps (parent vertex -> local vertex, parent triangle
// -> seen), cleared on return.
Patch build_local_patch(const Surface& parent, std::span<const uint32_t> tris,
                        ScratchMap& local, ScratchMap& seen) {
  Patch p;
  for (uint32_t t : tris) {
    if (seen.has(t)) continue;
    seen.set(t, 1);
    Tri lt{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = parent.triangles[t][k];
      if (!local.has(v)) {
        local.set(v, uint32_t(p.vertex_ids.size()));
        p.vertex_ids.push_back(v);
        p.mesh.positions.push_back(parent.positions[v]);
      }
      lt[k] = local.get(v);
    }
    p.mesh.triangles.push_back(lt);
    p.triangle_ids.push_back(t);
  }
  local.clear();
  seen.clear();
  p.area = p.mesh.area();
  return p;
}

}  // namespace

Patch local_patch(const Surface& parent, std::span<const uint32_t> tris) {
  ScratchMap local(parent.vertex_count()), seen(parent.triangle_count());
  return build_local_patch(parent, tris, local, seen);
}

namespace {

// Local triangle groups around vertex v that are connected through the fan; returns the
// group id per fan entry and the number of groups.
uint32_t fan_groups(const Surface& m, std::span<const uint32_t> fan, uint32_t v,
                    std::vector<uint32_t>& group) {
  group.resize(fan.size());
  std::iota(group.begin(), group.end(), 0u);
  auto find = [&](uint32_t x) {
    while (group[x] != x) x = group[x] = group[group[x]];
    return x;
  };
  for (size_t i = 0; i < fan.size(); ++i)
    for (size_t j = i + 1; j < fan.size(); ++j) {
      int shared = 0;
      for (uint32_t a : m.triangles[fan[i]])
        for (uint32_t b : m.triangles[fan[j]]) shared += (a == b && a != v);
      if (shared > 0) group[find(uint32_t(j))] = find(uint32_t(i));
    }
  uint32_t count = 0;
  for (size_t i = 0; i < fan.size(); ++i) {
    group[i] = find(uint32_t(i));
    count += group[i] == i;
  }
  return count;
}

// Marks the triangles to drop at nonmanifold vertices: all fan groups but the largest.
void drop_small_fans(const Surface& m, const Adjacency& vt, const ManifoldFlags& f,
                     std::vector<uint8_t>& drop) {
  std::vector<uint32_t> group;
  for (uint32_t v = 0; v < m.vertex_count(); ++v) {
    if (!f.vertex_nonmanifold[v]) continue;
    const auto fan = vt.of(v);
    fan_groups(m, fan, v, group);
    std::vector<uint32_t> size(fan.size(), 0);
    for (uint32_t g : group) ++size[g];
    const uint32_t keep = uint32_t(std::max_element(size.begin(), size.end()) - size.begin());
    for (size_t i = 0; i < fan.size(); ++i)
      if (group[i] != keep) drop[fan[i]] = 1;
  }
}

// Local triangles edge-connected to triangle `start` (not crossing dropped ones).
std::vector<uint8_t> edge_component(const Surface& m, const Adjacency& vt, uint32_t start,
                                    const std::vector<uint8_t>& drop) {
  std::vector<uint8_t> in(m.triangle_count(), 0);
  std::vector<uint32_t> stack{start};
  in[start] = 1;
  while (!stack.empty()) {
    const uint32_t t = stack.back();
    stack.pop_back();
    const Tri& tri = m.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tri[k], b = tri[(k + 1) % 3];
      for (uint32_t u : vt.of(a)) {
        if (in[u] || drop[u]) continue;
        const Tri& tu = m.triangles[u];
        if (tu[0] == b || tu[1] == b || tu[2] == b) {
          in[u] = 1;
          stack.push_back(u);
        }
      }
    }
  }
  return in;
}

// One trimming round; returns the parent triangles kept (seed's edge component, no
// nonmanifold edge, no small fan). Empty when the seed triangle itself is dropped.
std::vector<uint32_t> trim_round(const Patch& p, uint32_t seed_local) {
  const ManifoldFlags f = manifold_flags(p.mesh.triangles, p.mesh.vertex_count());
  std::vector<uint8_t> drop(p.mesh.triangle_count(), 0);
  for (size_t t = 0; t < drop.size(); ++t) {
    const Tri& tri = p.mesh.triangles[t];
    const bool repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
    drop[t] = f.triangle_on_nonmanifold_edge[t] || repeated;
  }
  const Adjacency vt = vertex_triangles(p.mesh);
  drop_small_fans(p.mesh, vt, f, drop);
  std::vector<uint32_t> kept;
  if (drop[seed_local]) return kept;
  const std::vector<uint8_t> in = edge_component(p.mesh, vt, seed_local, drop);
  for (size_t t = 0; t < in.size(); ++t)
    if (in[t]) kept.push_back(p.triangle_ids[t]);
  return kept;
}

uint32_t local_index(const Patch& p, uint32_t parent_triangle) {
  for (size_t t = 0; t < p.triangle_ids.size(); ++t)
    if (p.triangle_ids[t] == parent_triangle) return uint32_t(t);
  return kNone;
}

PatchReject reject_reason(const ManifoldReport& r) {
  if (r.skipped_triangles) return PatchReject::kDegenerateTriangle;
  if (r.nonmanifold_edges) return PatchReject::kNonmanifoldEdge;
  if (r.isolated_triangles) return PatchReject::kIsolatedTriangle;
  if (r.nonmanifold_vertices) return PatchReject::kNonmanifoldVertex;
  if (r.inconsistent_edges) return PatchReject::kInconsistentOrientation;
  if (r.components > 1) return PatchReject::kDisconnected;
  if (r.boundary_edges == 0) return PatchReject::kClosed;
  if (r.boundary_loops > 1) return PatchReject::kMultipleBoundaries;
  if (r.euler_characteristic != 1) return PatchReject::kNotGenusZero;
  return PatchReject::kNone;
}

// The ordered boundary loop of a manifold patch with one loop; empty if it does not close.
// Boundary edges are the undirected edges met once (sorted keys, no hashing).
std::vector<uint32_t> ordered_loop(const Surface& m) {
  auto key = [](uint32_t a, uint32_t b) {
    return uint64_t(std::min(a, b)) << 32 | std::max(a, b);
  };
  std::vector<uint64_t> keys;
  keys.reserve(3 * m.triangle_count());
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) keys.push_back(key(t[k], t[(k + 1) % 3]));
  std::sort(keys.begin(), keys.end());
  auto once = [&](uint64_t e) {
    const auto [lo, hi] = std::equal_range(keys.begin(), keys.end(), e);
    return hi - lo == 1;
  };
  std::vector<uint32_t> next(m.vertex_count(), kNone);
  uint32_t start = kNone;
  size_t edges = 0;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      if (once(key(t[k], t[(k + 1) % 3]))) {
        next[t[k]] = t[(k + 1) % 3];
        start = std::min(start, t[k]);
        ++edges;
      }
  std::vector<uint32_t> loop;
  if (start == kNone) return loop;
  for (uint32_t v = start; loop.size() <= edges; v = next[v]) {
    if (v == kNone) return {};
    loop.push_back(v);
    if (next[v] == start) break;
  }
  if (loop.size() != edges) return {};
  return loop;
}

// Vertices of filled holes that Dijkstra never reached get the patch radius.
void set_distances(const Growth& g, Patch& p) {
  p.vertex_distance.resize(p.vertex_ids.size());
  p.radius = 0.0;
  for (size_t v = 0; v < p.vertex_ids.size(); ++v) {
    p.vertex_distance[v] = g.distance[p.vertex_ids[v]];
    if (std::isfinite(p.vertex_distance[v])) p.radius = std::max(p.radius, p.vertex_distance[v]);
  }
  for (double& d : p.vertex_distance)
    if (!std::isfinite(d)) d = p.radius;
}

Status check_arguments(const Surface& parent, const PatchContext& ctx, const SurfacePoint& seed,
                       const PatchOptions& opt, std::span<const uint8_t> excluded) {
  if (seed.triangle >= parent.triangle_count())
    return invalid_argument("extract_patch: seed triangle " + std::to_string(seed.triangle) +
                            " out of range");
  if (!(opt.area > 0.0) && !(opt.radius > 0.0))
    return invalid_argument("extract_patch: neither area nor radius is positive");
  if (ctx.vertex_triangles.offsets.size() != parent.vertex_count() + 1)
    return invalid_argument("extract_patch: context built for another surface");
  if (!excluded.empty() && excluded.size() != parent.triangle_count())
    return invalid_argument("extract_patch: exclusion list size differs from triangle count");
  for (uint32_t v : parent.triangles[seed.triangle])
    if (v >= parent.vertex_count()) return invalid_argument("extract_patch: bad seed triangle");
  return Status::ok_status();
}

// Turns grown parent triangles into a patch: fill holes, trim (bounded rounds), validate.
class Candidate {
 public:
  Candidate(const Surface& parent, const PatchContext& ctx, std::span<const uint8_t> excluded,
            const PatchOptions& opt, uint32_t seed_triangle)
      : parent_(parent), ctx_(ctx), excluded_(excluded), opt_(opt), seed_(seed_triangle),
        vertex_map_(parent.vertex_count()), triangle_map_(parent.triangle_count()) {}

  Patch make(std::span<const uint32_t> grown) {
    std::vector<uint32_t> tris(grown.begin(), grown.end());
    uint32_t holes = 0;
    if (opt_.trim)
      holes = fill_holes(parent_, ctx_, excluded_, opt_.max_hole_triangles, tris, triangle_map_);
    Patch p = build_local_patch(parent_, tris, vertex_map_, triangle_map_);
    bool validated = false;  // p.reject is up to date
    for (int round = 0; opt_.trim && round < 8; ++round) {
      validated = true;
      if (validate_patch(p) == PatchReject::kNone) break;
      const uint32_t seed_local = local_index(p, seed_);
      if (seed_local == kNone) break;
      const std::vector<uint32_t> kept = trim_round(p, seed_local);
      if (kept.empty() || kept.size() == p.triangle_ids.size()) break;  // no progress
      p = build_local_patch(parent_, kept, vertex_map_, triangle_map_);
      validated = false;
    }
    if (!validated) validate_patch(p);
    p.holes_filled = holes;
    p.triangles_trimmed = uint32_t(tris.size() - p.triangle_ids.size());
    return p;
  }

 private:
  const Surface& parent_;
  const PatchContext& ctx_;
  std::span<const uint8_t> excluded_;
  const PatchOptions& opt_;
  uint32_t seed_;
  ScratchMap vertex_map_, triangle_map_;  // shared by the probes of one extraction
};

}  // namespace

std::string_view patch_reject_name(PatchReject r) {
  switch (r) {
    case PatchReject::kNone: return "none";
    case PatchReject::kSeedExcluded: return "seed_excluded";
    case PatchReject::kEmpty: return "empty";
    case PatchReject::kNonmanifoldEdge: return "nonmanifold_edge";
    case PatchReject::kIsolatedTriangle: return "isolated_triangle";
    case PatchReject::kNonmanifoldVertex: return "nonmanifold_vertex";
    case PatchReject::kInconsistentOrientation: return "inconsistent_orientation";
    case PatchReject::kClosed: return "closed";
    case PatchReject::kMultipleBoundaries: return "multiple_boundaries";
    case PatchReject::kNotGenusZero: return "not_genus_zero";
    case PatchReject::kDisconnected: return "disconnected";
    case PatchReject::kDegenerateTriangle: return "degenerate_triangle";
  }
  return "unknown";
}

PatchContext make_patch_context(const Surface& parent) {
  return PatchContext{vertex_triangles(parent)};
}

PatchOptions target_options(const PatchOptions& source) {
  PatchOptions t = source;
  t.area = source.area * source.target_area_scale;
  t.radius = source.radius * std::sqrt(std::max(source.target_area_scale, 0.0));
  return t;
}

PatchReject validate_patch(Patch& patch) {
  patch.boundary_loop.clear();
  if (patch.mesh.triangle_count() == 0) return patch.reject = PatchReject::kEmpty;
  const ManifoldReport r = check_manifold(patch.mesh.triangles, patch.mesh.vertex_count());
  patch.reject = reject_reason(r);
  if (patch.reject != PatchReject::kNone) return patch.reject;
  patch.boundary_loop = ordered_loop(patch.mesh);
  if (patch.boundary_loop.empty()) patch.reject = PatchReject::kMultipleBoundaries;
  return patch.reject;
}

StatusOr<Patch> patch_from_triangles(const Surface& parent,
                                     std::span<const uint32_t> triangle_ids) {
  for (uint32_t t : triangle_ids)
    if (t >= parent.triangle_count())
      return invalid_argument("patch_from_triangles: triangle " + std::to_string(t) +
                              " out of range");
  Patch p = local_patch(parent, triangle_ids);
  validate_patch(p);
  return p;
}

StatusOr<Patch> extract_patch(const Surface& parent, const PatchContext& context,
                              const SurfacePoint& seed, const PatchOptions& options,
                              std::span<const uint8_t> excluded) {
  MC_RETURN_IF_ERROR(check_arguments(parent, context, seed, options, excluded));
  Patch p;
  if (!usable(excluded, seed.triangle)) {
    p.seed = seed;
    p.reject = PatchReject::kSeedExcluded;
    return p;
  }
  const Growth g = grow(parent, context, seed, options, excluded);
  Candidate whole(parent, context, excluded, options, seed.triangle);
  p = whole.make(g.triangles);
  if (!p.valid() && options.trim && options.shrink_to_disk) {
    // The largest disk among the growth's prefixes, by bisection: a patch that wrapped around
    // a thin part (an annulus) or met a large hole shrinks back to before it did.
    // Once a disk is found, the search stops when the bracket is narrower than
    // shrink_tolerance of the growth: each probe re-runs filling, trimming and validation.
    const size_t slack = size_t(std::max(0.0, options.shrink_tolerance) * double(g.triangles.size()));
    size_t lo = 1, hi = g.triangles.size() - 1;
    while (lo <= hi && hi < g.triangles.size() && !(p.valid() && hi - lo < slack)) {
      const size_t mid = lo + (hi - lo) / 2;
      Patch c = whole.make(std::span(g.triangles).first(mid));
      if (c.valid()) {
        p = std::move(c);
        p.shrunk = true;
        p.triangles_trimmed += uint32_t(g.triangles.size() - mid);
        lo = mid + 1;
      } else {
        hi = mid - 1;
      }
    }
  }
  p.seed = seed;
  p.seed_position = parent.point(seed);
  set_distances(g, p);
  return p;
}

void PatchStats::add_patch(const Patch& p) {
  if (p.valid()) {
    ++extracted;
  } else {
    add(p.reject);
  }
  shrunk += p.shrunk;
  holes_filled += p.holes_filled;
  triangles_trimmed += p.triangles_trimmed;
}

}  // namespace mc::match
