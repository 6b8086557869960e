// Manifold checks (thesis §2.2 criteria, §4.1's three patch criteria); see manifold.h.
//
// Half-edges are bucketed by their lower vertex with a counting sort and sorted by the upper
// vertex inside each (small) bucket, so the undirected edges come out grouped in linear time.
// The fan criterion is tested per vertex: two triangles around v are adjacent through the fan
// when they share a second vertex w (the edge vw); a union-find over the fan counts its
// connected groups.
#include "matcher/manifold.h"

#include "matcher/union_find.h"

#include <algorithm>
#include <numeric>

namespace mc::match {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

struct HalfEdge {
  uint32_t hi;
  uint32_t tri;
  bool forward;  // the triangle walks lo -> hi
};

// Compressed incidence: rows of `items` per key, as in Adjacency.
template <typename T>
struct Buckets {
  std::vector<uint32_t> offsets;
  std::vector<T> items;
};

struct Input {
  std::span<const Tri> triangles;
  size_t vertex_count;
  std::vector<uint32_t> label;  // per triangle; kNone = skipped
};

Buckets<HalfEdge> bucket_half_edges(const Input& in) {
  Buckets<HalfEdge> b;
  b.offsets.assign(in.vertex_count + 1, 0);
  for (size_t t = 0; t < in.triangles.size(); ++t) {
    if (in.label[t] == kNone) continue;
    const Tri& tri = in.triangles[t];
    for (int k = 0; k < 3; ++k) ++b.offsets[std::min(tri[k], tri[(k + 1) % 3]) + 1];
  }
  for (size_t v = 0; v < in.vertex_count; ++v) b.offsets[v + 1] += b.offsets[v];
  b.items.resize(b.offsets.back());
  std::vector<uint32_t> fill(b.offsets.begin(), b.offsets.end() - 1);
  for (size_t t = 0; t < in.triangles.size(); ++t) {
    if (in.label[t] == kNone) continue;
    const Tri& tri = in.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tri[k], c = tri[(k + 1) % 3];
      const uint32_t lo = std::min(a, c);
      b.items[fill[lo]++] = HalfEdge{std::max(a, c), uint32_t(t), a < c};
    }
  }
  for (size_t v = 0; v < in.vertex_count; ++v)
    std::sort(b.items.begin() + b.offsets[v], b.items.begin() + b.offsets[v + 1],
              [](const HalfEdge& x, const HalfEdge& y) { return x.hi < y.hi; });
  return b;
}

Buckets<uint32_t> vertex_incidence(const Input& in) {
  Buckets<uint32_t> b;
  b.offsets.assign(in.vertex_count + 1, 0);
  for (size_t t = 0; t < in.triangles.size(); ++t)
    if (in.label[t] != kNone)
      for (uint32_t v : in.triangles[t]) ++b.offsets[v + 1];
  for (size_t v = 0; v < in.vertex_count; ++v) b.offsets[v + 1] += b.offsets[v];
  b.items.resize(b.offsets.back());
  std::vector<uint32_t> fill(b.offsets.begin(), b.offsets.end() - 1);
  for (size_t t = 0; t < in.triangles.size(); ++t)
    if (in.label[t] != kNone)
      for (uint32_t v : in.triangles[t]) b.items[fill[v]++] = uint32_t(t);
  return b;
}

// Number of groups of the fan of v connected across edges through v.
class FanChecker {
 public:
  uint32_t groups(std::span<const uint32_t> fan, std::span<const Tri> triangles, uint32_t v) {
    spokes_.clear();
    for (uint32_t i = 0; i < fan.size(); ++i)
      for (uint32_t w : triangles[fan[i]])
        if (w != v) spokes_.push_back({w, i});
    std::sort(spokes_.begin(), spokes_.end());
    uf_.reset(fan.size());
    for (size_t i = 1; i < spokes_.size(); ++i)
      if (spokes_[i].first == spokes_[i - 1].first)
        uf_.unite(spokes_[i].second, spokes_[i - 1].second);
    uint32_t count = 0;
    for (uint32_t i = 0; i < fan.size(); ++i) count += uf_.find(i) == i;
    return count;
  }

 private:
  std::vector<std::pair<uint32_t, uint32_t>> spokes_;
  UnionFind uf_{0};
};

struct Analysis {
  std::vector<ManifoldReport> reports;
  ManifoldFlags flags;
};

// Edges: boundary, nonmanifold and inconsistent counts; marks triangles that share an edge.
void analyze_edges(const Input& in, const std::vector<uint32_t>& vertex_label, Analysis& a,
                   std::vector<uint8_t>& shares_edge, UnionFind& boundary) {
  const Buckets<HalfEdge> he = bucket_half_edges(in);
  ManifoldFlags& f = a.flags;
  for (uint32_t lo = 0; lo < in.vertex_count; ++lo) {
    const uint32_t end = he.offsets[lo + 1];
    for (uint32_t i = he.offsets[lo]; i < end;) {
      uint32_t j = i + 1;
      while (j < end && he.items[j].hi == he.items[i].hi) ++j;
      const uint32_t count = j - i, hi = he.items[i].hi;
      ManifoldReport& r = a.reports[vertex_label[lo]];
      ++r.edges;
      if (count == 1) {
        ++r.boundary_edges;
        boundary.unite(lo, hi);
        f.vertex_on_boundary[lo] = f.vertex_on_boundary[hi] = 1;
      } else {
        for (uint32_t k = i; k < j; ++k) shares_edge[he.items[k].tri] = 1;
      }
      if (count > 2) {
        ++r.nonmanifold_edges;
        for (uint32_t k = i; k < j; ++k) f.triangle_on_nonmanifold_edge[he.items[k].tri] = 1;
      }
      if (count == 2 && he.items[i].forward == he.items[i + 1].forward) ++r.inconsistent_edges;
      i = j;
    }
  }
}

Analysis analyze(const Input& in, uint32_t label_count) {
  Analysis a;
  a.reports.assign(label_count, ManifoldReport{});
  ManifoldFlags& f = a.flags;
  f.triangle_on_nonmanifold_edge.assign(in.triangles.size(), 0);
  f.triangle_isolated.assign(in.triangles.size(), 0);
  f.vertex_nonmanifold.assign(in.vertex_count, 0);
  f.vertex_on_boundary.assign(in.vertex_count, 0);

  const Buckets<uint32_t> vt = vertex_incidence(in);
  std::vector<uint32_t> vertex_label(in.vertex_count, kNone);
  UnionFind components(in.vertex_count);
  for (size_t t = 0; t < in.triangles.size(); ++t) {
    if (in.label[t] == kNone) continue;
    ++a.reports[in.label[t]].triangles;
    const Tri& tri = in.triangles[t];
    components.unite(tri[0], tri[1]);
    components.unite(tri[0], tri[2]);
  }
  for (uint32_t v = 0; v < in.vertex_count; ++v)
    if (vt.offsets[v] != vt.offsets[v + 1]) vertex_label[v] = in.label[vt.items[vt.offsets[v]]];

  std::vector<uint8_t> shares_edge(in.triangles.size(), 0);
  UnionFind boundary(in.vertex_count);
  analyze_edges(in, vertex_label, a, shares_edge, boundary);
  for (size_t t = 0; t < in.triangles.size(); ++t) {
    if (in.label[t] == kNone || shares_edge[t]) continue;
    f.triangle_isolated[t] = 1;
    ++a.reports[in.label[t]].isolated_triangles;
  }

  FanChecker fans;
  for (uint32_t v = 0; v < in.vertex_count; ++v) {
    if (vertex_label[v] == kNone) continue;
    ManifoldReport& r = a.reports[vertex_label[v]];
    ++r.vertices;
    const std::span<const uint32_t> fan(vt.items.data() + vt.offsets[v],
                                        vt.items.data() + vt.offsets[v + 1]);
    if (fans.groups(fan, in.triangles, v) > 1) {
      f.vertex_nonmanifold[v] = 1;
      ++r.nonmanifold_vertices;
    }
    if (components.find(v) == v) ++r.components;
    if (f.vertex_on_boundary[v] && boundary.find(v) == v) ++r.boundary_loops;
  }
  for (ManifoldReport& r : a.reports)
    r.euler_characteristic = int64_t(r.vertices) - int64_t(r.edges) + int64_t(r.triangles);
  return a;
}

bool valid_triangle(const Tri& t, size_t vertex_count) {
  return t[0] < vertex_count && t[1] < vertex_count && t[2] < vertex_count && t[0] != t[1] &&
         t[1] != t[2] && t[0] != t[2];
}

// Labels per triangle (kNone for skipped ones); counts skipped triangles into `skipped`.
Input make_input(std::span<const Tri> triangles, size_t vertex_count,
                 std::span<const uint32_t> labels, uint32_t label_count, bool all_zero,
                 std::vector<uint64_t>& skipped) {
  Input in{triangles, vertex_count, std::vector<uint32_t>(triangles.size(), kNone)};
  skipped.assign(label_count, 0);
  for (size_t t = 0; t < triangles.size(); ++t) {
    const uint32_t l = all_zero ? 0u : (t < labels.size() ? labels[t] : kNone);
    if (l >= label_count) continue;
    if (valid_triangle(triangles[t], vertex_count)) {
      in.label[t] = l;
    } else {
      ++skipped[l];
    }
  }
  return in;
}

Analysis run(std::span<const Tri> triangles, size_t vertex_count,
             std::span<const uint32_t> labels, uint32_t label_count, bool all_zero) {
  std::vector<uint64_t> skipped;
  const Input in = make_input(triangles, vertex_count, labels, label_count, all_zero, skipped);
  Analysis a = analyze(in, label_count);
  for (uint32_t l = 0; l < label_count; ++l) a.reports[l].skipped_triangles = skipped[l];
  return a;
}

}  // namespace

ManifoldReport check_manifold(std::span<const Tri> triangles, size_t vertex_count) {
  return run(triangles, vertex_count, {}, 1, true).reports[0];
}

std::vector<ManifoldReport> check_manifold_per_label(std::span<const Tri> triangles,
                                                     size_t vertex_count,
                                                     std::span<const uint32_t> triangle_label,
                                                     uint32_t label_count) {
  // A triangle without a label (triangle_label shorter than triangles) is skipped.
  return run(triangles, vertex_count, triangle_label, label_count, false).reports;
}

ManifoldFlags manifold_flags(std::span<const Tri> triangles, size_t vertex_count) {
  return run(triangles, vertex_count, {}, 1, true).flags;
}

}  // namespace mc::match
