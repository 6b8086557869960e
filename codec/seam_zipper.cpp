// Snap and fill: see seam_zipper.h.
#include "codec/seam_zipper.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "codec/seam_fill.h"
#include "matcher/point_kd_tree.h"

namespace mc {
namespace {

using match::Vec3;
constexpr uint32_t kNone = UINT32_MAX;

Vec3 to_eigen(const Vec3f& p) { return {double(p[0]), double(p[1]), double(p[2])}; }

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

bool fail(Seam& seam, const char* why) {
  seam.failure = why;
  return false;
}

void add_near(const SeamInput& in, const Vec3& p, std::vector<uint32_t>& out) {
  const Triangle t = in.nearest_reused(p);
  out.insert(out.end(), t.begin(), t.end());
}

// Along a remainder loop the snapped targets must walk the reused loop against its direction
// (the two regions face each other across the gap, each on the left of its own boundary). A
// step forward along the reused loop would lay the remainder triangle over the reused one:
// such a vertex snaps onto its predecessor's target instead (the remainder edge collapses).
constexpr int kSnapWalk = 8;  // steps along the reused loop that count as "a short way"

void keep_snaps_monotone(const std::unordered_map<uint32_t, uint32_t>& a_next,
                         const std::unordered_map<uint32_t, uint32_t>& b_next,
                         std::unordered_map<uint32_t, uint32_t>& snap) {
  std::unordered_map<uint32_t, uint32_t> a_prev;
  for (const auto& [v, w] : a_next) a_prev.emplace(w, v);
  auto steps = [](const std::unordered_map<uint32_t, uint32_t>& next, uint32_t from, uint32_t to) {
    for (int k = 1; k <= kSnapWalk; ++k) {
      auto it = next.find(from);
      if (it == next.end()) return kSnapWalk + 1;
      from = it->second;
      if (from == to) return k;
    }
    return kSnapWalk + 1;
  };
  std::vector<uint32_t> starts;
  for (const auto& [u, w] : b_next) starts.push_back(u);
  std::sort(starts.begin(), starts.end());
  std::unordered_set<uint32_t> seen;
  for (uint32_t start : starts) {
    if (seen.count(start)) continue;
    for (uint32_t u = start;;) {
      seen.insert(u);
      auto it = b_next.find(u);
      if (it == b_next.end() || it->second == start || seen.count(it->second)) break;
      const uint32_t w = it->second;
      const uint32_t su = snap.at(u), sw = snap.at(w);
      if (su != sw && steps(a_next, su, sw) < steps(a_prev, su, sw)) snap[w] = su;
      u = w;
    }
  }
}

// A remainder triangle (x, y, z) whose edge x -> y was snapped onto two reused boundary vertices
// that are not neighbours on the reused loop spans a chord of it: the gap polygon between the
// chord and the loop's path y -> ... -> x is the fill's. Where the reused region bulges across
// the chord (towards z), that polygon lies over reused triangles, and its fill faces the
// other way: a fold, manifold but back-facing, which the next frame's reuse inherits (measured
// on `mccorpus blobs` at 48 voxels, frame 1 from a keyframe of 0: 78 of 96 fill triangles faced
// away from the new frame; session 15, spec/MATCHING.md "Folds"). Such a triangle
// becomes the fan (p[j+1], p[j], z) over the path instead, which meets the reused boundary edge
// by edge and leaves no gap there, when every triangle of the fan faces the way the new frame
// does (`normal`: the new-frame triangle's). Appends the fan and returns true, or returns false.
constexpr double kFanMinCosine = 0.2;  // as the planner's fold test of reused triangles

bool fan_over_bulge(const std::unordered_map<uint32_t, uint32_t>& a_next,
                    std::span<const Vec3> a_pos, std::span<const Vec3> frame_pos,
                    const Vec3& normal, const match::Tri& snapped, std::vector<match::Tri>& out) {
  int first = -1;  // the corner x whose edge to the next corner runs between reused vertices
  for (int k = 0; k < 3; ++k) {
    const uint32_t x = snapped[size_t(k)], y = snapped[size_t((k + 1) % 3)],
                   z = snapped[size_t((k + 2) % 3)];
    if ((x & y & kReusedBit) && !(z & kReusedBit)) first = k;
  }
  if (first < 0 || !(normal.norm() > 0)) return false;
  const uint32_t x = snapped[size_t(first)] & ~kReusedBit,
                 y = snapped[size_t((first + 1) % 3)] & ~kReusedBit,
                 z = snapped[size_t((first + 2) % 3)];
  std::vector<uint32_t> path{y};
  while (path.back() != x) {
    auto it = a_next.find(path.back());
    if (it == a_next.end() || path.size() > size_t(kSnapWalk)) return false;
    path.push_back(it->second);
  }
  if (path.size() < 3) return false;  // y -> x is a reused boundary edge: no gap
  const Vec3 n = normal.normalized();
  const Vec3& pz = frame_pos[z];
  auto facing = [&](const Vec3& a, const Vec3& b) { return (b - a).cross(pz - a).dot(n); };
  double fan = 0.0;
  for (size_t j = 0; j + 1 < path.size(); ++j) {
    const Vec3 &a = a_pos[path[j + 1]], &b = a_pos[path[j]];
    const double f = facing(a, b);
    if (!(f > kFanMinCosine * (b - a).cross(pz - a).norm())) return false;
    fan += f;
  }
  // The fan covers the triangle plus the gap: less than the triangle where the gap is negative.
  if (!(fan < facing(a_pos[x], a_pos[y]))) return false;
  for (size_t j = 0; j + 1 < path.size(); ++j)
    out.push_back({path[j + 1] | kReusedBit, path[j] | kReusedBit, z});
  return true;
}

}  // namespace

bool boundary_next(const std::vector<match::Tri>& triangles, std::span<const uint8_t> in_set,
                   bool interior_only, std::unordered_map<uint32_t, uint32_t>& next,
                   uint32_t* pinched) {
  std::unordered_map<uint64_t, uint32_t> in_directed, all_directed;
  for (size_t f = 0; f < triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const uint64_t key = edge_key(triangles[f][size_t(k)], triangles[f][size_t((k + 1) % 3)]);
      if (interior_only) ++all_directed[key];  // only asked for then
      if (in_set[f]) ++in_directed[key];
    }
  next.clear();
  for (const auto& [key, n] : in_directed) {
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
    if (in_directed.count(edge_key(b, a))) continue;
    if (interior_only && !all_directed.count(edge_key(b, a))) continue;
    if (!next.emplace(a, b).second) {
      if (pinched) *pinched = a;
      return false;
    }
  }
  return true;
}

// Sorted directed edge keys, each run one edge's uses; the reverse found by binary search.
std::vector<uint32_t> irregular_edge_vertices(const std::vector<Triangle>& triangles) {
  std::vector<uint64_t> directed;
  directed.reserve(triangles.size() * 3);
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) directed.push_back(edge_key(t[size_t(k)], t[size_t((k + 1) % 3)]));
  std::sort(directed.begin(), directed.end());
  auto uses = [&](uint64_t key) {
    const auto range = std::equal_range(directed.begin(), directed.end(), key);
    return size_t(range.second - range.first);
  };
  std::vector<uint32_t> out;
  for (size_t first = 0; first < directed.size();) {
    const uint64_t key = directed[first];
    size_t end = first + 1;
    while (end < directed.size() && directed[end] == key) ++end;
    const uint32_t a = uint32_t(key >> 32), b = uint32_t(key & 0xffffffffu);
    if (end - first > 1 || uses(edge_key(b, a)) != 1) {
      out.push_back(a);
      out.push_back(b);
    }
    first = end;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Each vertex's link: the directed edges (b, c) opposite it in its triangles (v, b, c), the
// first of each b in triangle order. One fan is a link that is one cycle (an inner vertex) or
// one path (a boundary vertex): walked from the path's start, or from anywhere on a cycle, it
// visits every edge. Sorted corners instead of maps per vertex: ids may be sparse (the seam
// check tags reused vertices with a high bit).
std::vector<uint32_t> pinched_vertices(const std::vector<Triangle>& triangles) {
  struct Corner {
    uint32_t v, b, c, order;
  };
  std::vector<Corner> corners;
  corners.reserve(triangles.size() * 3);
  uint32_t order = 0;
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k)
      corners.push_back({t[size_t(k)], t[size_t((k + 1) % 3)], t[size_t((k + 2) % 3)], order++});
  std::sort(corners.begin(), corners.end(), [](const Corner& x, const Corner& y) {
    return std::tie(x.v, x.b, x.order) < std::tie(y.v, y.b, y.order);
  });
  std::vector<uint32_t> out, link_b, link_c, sorted_c;
  for (size_t first = 0; first < corners.size();) {
    const uint32_t v = corners[first].v;
    link_b.clear();
    link_c.clear();
    size_t end = first;
    for (; end < corners.size() && corners[end].v == v; ++end)
      if (link_b.empty() || link_b.back() != corners[end].b) {
        link_b.push_back(corners[end].b);
        link_c.push_back(corners[end].c);
      }
    first = end;
    sorted_c = link_c;
    std::sort(sorted_c.begin(), sorted_c.end());
    // A path's start is a b that is no edge's c; more than one start is more than one fan.
    size_t starts = 0, start = 0;
    for (size_t k = 0; k < link_b.size(); ++k)
      if (!std::binary_search(sorted_c.begin(), sorted_c.end(), link_b[k])) ++starts, start = k;
    if (starts > 1) {
      out.push_back(v);
      continue;
    }
    size_t steps = 0;
    uint32_t at = link_b[start];
    do {
      auto it = std::lower_bound(link_b.begin(), link_b.end(), at);
      if (it == link_b.end() || *it != at) break;
      at = link_c[size_t(it - link_b.begin())];
      ++steps;
    } while (at != link_b[start] && steps <= link_b.size());
    if (steps < link_b.size()) out.push_back(v);
  }
  return out;  // ascending: the corners are sorted by vertex
}

// The seam, by snapping and filling: every remainder vertex on a seam moves onto its nearest
// reused boundary vertex (and is welded to it); what lies between the reused boundary and the
// snapped remainder edges is a set of polygons whose corners are all reused vertices, traced
// as cycles of directed edges with the gap on their left and closed by ear clipping. This
// handles any number of loops on either side (a remainder loop running along several reused
// components, reused holes with no remainder inside) without pairing loops.
bool zip_seam(const SeamInput& in, Seam& seam) {
  seam = Seam();
  std::unordered_map<uint32_t, uint32_t> snap;  // remainder seam vertex -> reused vertex
  const match::Surface& T = in.frame;
  const Mesh& a = in.reused;
  std::vector<match::Tri> a_tris(a.triangles.begin(), a.triangles.end());
  std::vector<uint8_t> all(a_tris.size(), 1);
  std::unordered_map<uint32_t, uint32_t> a_next, b_next;
  uint32_t pinched = kNone;
  if (!boundary_next(a_tris, all, false, a_next, &pinched)) {
    seam.trouble.push_back(pinched);
    return fail(seam, "reused boundary not simple");
  }
  if (!boundary_next(T.triangles, in.in_remainder, true, b_next, &pinched)) {
    add_near(in, T.positions[pinched], seam.trouble);
    return fail(seam, "remainder boundary not simple");
  }
  seam.remainder.clear();
  if (a_next.empty() && b_next.empty()) {
    for (uint32_t f = 0; f < T.triangle_count(); ++f)
      if (in.in_remainder[f]) seam.remainder.push_back(T.triangles[f]);
    return true;
  }
  if (a_next.empty()) {
    // The remainder's loops lie on a closed reused region (uncovered spots of a component
    // reused whole): cut the region open under them and plan again.
    for (const auto& [u, w] : b_next) add_near(in, T.positions[u], seam.trouble);
    return fail(seam, "remainder loops on a closed reused region");
  }
  std::vector<Vec3> a_pos(a.vertex_count());
  for (size_t i = 0; i < a.vertex_count(); ++i) a_pos[i] = to_eigen(a.positions[i]);
  std::vector<uint32_t> a_boundary;
  for (const auto& [v, w] : a_next) a_boundary.push_back(v);
  std::sort(a_boundary.begin(), a_boundary.end());
  std::vector<Vec3> points;
  for (uint32_t v : a_boundary) points.push_back(a_pos[v]);
  match::PointCloud cloud{&points};
  match::PointKdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();

  // Snap each seam vertex of the remainder; one that is far from every reused boundary vertex
  // (an island of the remainder inside the reused region, or a wide gap) cannot be snapped:
  // the reused triangles nearest to it are dropped and the plan redone.
  std::vector<uint32_t> b_seam;
  for (const auto& [u, w] : b_next) b_seam.push_back(u);
  std::sort(b_seam.begin(), b_seam.end());
  for (uint32_t u : b_seam) {
    const Vec3& p = T.positions[u];
    uint32_t idx = 0;
    double d2 = 0;
    tree.knnSearch(p.data(), 1, &idx, &d2);
    double len = 0;
    int edges = 0;
    for (uint32_t t : in.frame_vertex_triangles.of(u))
      for (uint32_t w : T.triangles[t])
        if (w != u) len += (T.positions[w] - p).norm(), ++edges;
    const double reach = 1.5 * len / std::max(edges, 1);
    if (d2 > reach * reach) {
      add_near(in, p, seam.trouble);
      continue;
    }
    snap[u] = a_boundary[idx];
  }
  if (!seam.trouble.empty()) return fail(seam, "remainder vertices too far from the reused boundary");
  keep_snaps_monotone(a_next, b_next, snap);

  // The remainder triangles after snapping: those collapsed to an edge or lying wholly on
  // reused vertices are dropped (the fill covers their place).
  auto key = [&](uint32_t v) {
    auto it = snap.find(v);
    return it == snap.end() ? v : (it->second | kReusedBit);
  };
  for (uint32_t f = 0; f < T.triangle_count(); ++f) {
    if (!in.in_remainder[f]) continue;
    const match::Tri& t = T.triangles[f];
    const match::Tri k{key(t[0]), key(t[1]), key(t[2])};
    if (k[0] == k[1] || k[1] == k[2] || k[2] == k[0]) continue;
    if ((k[0] & k[1] & k[2]) & kReusedBit) continue;
    if (!fan_over_bulge(a_next, a_pos, T.positions, T.triangle_cross(f), k, seam.remainder))
      seam.remainder.push_back(k);
  }
  // The snapped remainder's open edges must lie on the gap's border: between two reused
  // vertices (or on the new frame's own open boundary).
  std::unordered_map<uint64_t, int> b_directed;
  std::vector<ReusedEdge> between;  // its edges between reused vertices, for the fill
  for (const match::Tri& t : seam.remainder)
    for (int k = 0; k < 3; ++k) {
      const uint32_t x = t[size_t(k)], y = t[size_t((k + 1) % 3)];
      ++b_directed[edge_key(x, y)];
      if ((x & y) & kReusedBit) between.push_back({x & ~kReusedBit, y & ~kReusedBit});
    }
  for (const auto& [e, n] : b_directed) {
    const uint32_t u = uint32_t(e >> 32), w = uint32_t(e & 0xffffffffu);
    if (b_directed.count(edge_key(w, u)) || ((u & w) & kReusedBit)) continue;
    if (!((u | w) & kReusedBit) && !in.frame_directed_edges.count(edge_key(w, u)))
      continue;  // the new frame's own open boundary
    add_near(in, T.positions[(u & kReusedBit) ? w : u], seam.trouble);
    return fail(seam, "remainder edge left open by snapping");
  }
  // The polygons between the reused boundary and those edges, cut by the fill rule that a
  // format 1.4 decoder applies itself (codec/seam_fill.h).
  SeamFill filled = fill_seam_gaps(a, between);
  if (!filled.status.ok()) {
    seam.trouble = std::move(filled.trouble);
    seam.failure = filled.status.message();
    return false;
  }
  seam.fill.reserve(filled.triangles.size());
  for (const Triangle& t : filled.triangles)
    seam.fill.push_back({t[0] | kReusedBit, t[1] | kReusedBit, t[2] | kReusedBit});
  return true;
}

std::vector<uint32_t> seam_conflicts(const SeamInput& in, const Seam& seam) {
  std::unordered_map<uint64_t, int> directed;
  auto add = [&](uint32_t x, uint32_t y, uint32_t z) {
    ++directed[edge_key(x, y)], ++directed[edge_key(y, z)], ++directed[edge_key(z, x)];
  };
  for (const Triangle& t : in.reused.triangles)
    add(t[0] | kReusedBit, t[1] | kReusedBit, t[2] | kReusedBit);
  for (const match::Tri& t : seam.remainder) add(t[0], t[1], t[2]);
  for (const match::Tri& t : seam.fill) add(t[0], t[1], t[2]);
  std::vector<uint32_t> out;
  for (const auto& [e, n] : directed) {
    const uint32_t u = uint32_t(e >> 32), w = uint32_t(e & 0xffffffffu);
    auto opposite = directed.find(edge_key(w, u));
    if (n == 1 && opposite != directed.end() && opposite->second == 1) continue;
    if (opposite == directed.end() && !((u | w) & kReusedBit) && !in.frame_directed_edges.count(edge_key(w, u)))
      continue;  // the new frame's own open boundary
    for (uint32_t x : {u, w}) {
      if (x & kReusedBit) out.push_back(x & ~kReusedBit);
      else add_near(in, in.frame.positions[x], out);
    }
  }
  std::vector<match::Tri> all;
  for (const Triangle& t : in.reused.triangles)
    all.push_back({t[0] | kReusedBit, t[1] | kReusedBit, t[2] | kReusedBit});
  all.insert(all.end(), seam.remainder.begin(), seam.remainder.end());
  all.insert(all.end(), seam.fill.begin(), seam.fill.end());
  for (uint32_t x : pinched_vertices(all)) {
    if (x & kReusedBit) out.push_back(x & ~kReusedBit);
    else if (!in.frame_pinched.count(x)) add_near(in, in.frame.positions[x], out);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace mc
