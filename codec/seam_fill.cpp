// The fill rule: see seam_fill.h and spec/FORMAT.md "Fill rule".
#include "codec/seam_fill.h"

#include <algorithm>
#include <string>
#include <unordered_set>

namespace mc {
namespace {

constexpr uint32_t kNone = UINT32_MAX;

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }
uint64_t undirected_key(uint32_t a, uint32_t b) { return edge_key(std::min(a, b), std::max(a, b)); }

template <typename F>
void for_each_edge(std::span<const Triangle> triangles, size_t vertices, F&& f) {
  for (const Triangle& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a != b && a < vertices && b < vertices) f(a, b);
    }
}

// A gap edge: the reverse of a region boundary edge or of a remainder edge between reused
// vertices that the remainder does not meet the other way. Its kind is 1 when its reverse is a
// region boundary edge, whichever side put it there.
struct GapEdge {
  uint32_t from, to;
  uint8_t kind;
  uint64_t key() const { return edge_key(from, to); }
  bool operator<(const GapEdge& o) const { return key() < o.key(); }
};

// The gap edges after opposite copies cancel in pairs, sorted by (from, to).
std::vector<GapEdge> gap_edges(std::span<const uint64_t> boundary,
                               std::span<const uint64_t> remainder) {
  auto has = [](std::span<const uint64_t> keys, uint64_t k) {
    return std::binary_search(keys.begin(), keys.end(), k);
  };
  std::vector<GapEdge> all;
  for (uint64_t e : boundary) all.push_back({uint32_t(e & 0xffffffffu), uint32_t(e >> 32), 1});
  for (uint64_t e : remainder) {
    const uint32_t a = uint32_t(e >> 32), b = uint32_t(e & 0xffffffffu);
    if (!has(remainder, edge_key(b, a))) all.push_back({b, a, uint8_t(has(boundary, e) ? 1 : 0)});
  }
  std::sort(all.begin(), all.end());
  std::vector<GapEdge> kept;
  kept.reserve(all.size());
  for (size_t i = 0; i < all.size();) {
    size_t j = i + 1;
    while (j < all.size() && all[j].key() == all[i].key()) ++j;
    const GapEdge reverse{all[i].to, all[i].from, 0};
    const auto [lo, hi] = std::equal_range(all.begin(), all.end(), reverse);
    for (size_t n = j - i; n > size_t(hi - lo); --n) kept.push_back(all[i]);
    i = j;
  }
  return kept;
}

// The ear clipping of one gap polygon (spec/FORMAT.md "Fill rule", clip()). `existing` holds
// the undirected edges a cut may not repeat among the polygons' corners, sorted.
struct EarClipper {
  std::span<const Vec3f> positions;
  std::vector<uint64_t> existing;
  std::unordered_set<uint64_t> cut;  // undirected keys of the edges cut so far
  uint64_t work = 0, budget = 0;

  bool exists(uint32_t a, uint32_t c) const {
    const uint64_t k = undirected_key(a, c);
    return std::binary_search(existing.begin(), existing.end(), k) || cut.count(k) != 0;
  }

  Status clip(std::vector<uint32_t> poly, std::vector<Triangle>& out) {
    auto p = [&](uint32_t v, int a) { return double(positions[v][size_t(a)]); };
    double nx = 0, ny = 0, nz = 0;
    for (size_t i = 0; i < poly.size(); ++i) {
      const uint32_t s = poly[i], t = poly[(i + 1) % poly.size()];
      nx += p(s, 1) * p(t, 2) - p(s, 2) * p(t, 1);
      ny += p(s, 2) * p(t, 0) - p(s, 0) * p(t, 2);
      nz += p(s, 0) * p(t, 1) - p(s, 1) * p(t, 0);
    }
    while (poly.size() > 3) {
      const size_t n = poly.size();
      work += n;
      if (work > budget)
        return limit_exceeded("seam fill: ear clipping past its work bound of " +
                              std::to_string(budget));
      size_t best = kNone;
      double best_len = 0;
      bool best_convex = false;
      for (size_t i = 0; i < n; ++i) {
        const uint32_t a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n];
        if (exists(a, c)) continue;
        const double ux = p(b, 0) - p(a, 0), uy = p(b, 1) - p(a, 1), uz = p(b, 2) - p(a, 2);
        const double wx = p(c, 0) - p(b, 0), wy = p(c, 1) - p(b, 1), wz = p(c, 2) - p(b, 2);
        const double cx = uy * wz - uz * wy, cy = uz * wx - ux * wz, cz = ux * wy - uy * wx;
        const bool convex = cx * nx + cy * ny + cz * nz > 0;
        const double dx = p(c, 0) - p(a, 0), dy = p(c, 1) - p(a, 1), dz = p(c, 2) - p(a, 2);
        const double len = dx * dx + dy * dy + dz * dz;
        if (best == kNone || (convex && !best_convex) || (convex == best_convex && len < best_len))
          best = i, best_len = len, best_convex = convex;
      }
      if (best == kNone) return corrupt_stream("seam fill: a gap polygon has no ear to cut");
      const uint32_t a = poly[(best + n - 1) % n], c = poly[(best + 1) % n];
      cut.insert(undirected_key(a, c));
      out.push_back({a, poly[best], c});
      poly.erase(poly.begin() + std::ptrdiff_t(best));
    }
    out.push_back({poly[0], poly[1], poly[2]});
    return Status();
  }
};

}  // namespace

std::vector<ReusedEdge> edges_between_reused(std::span<const Triangle> triangles,
                                             uint32_t reused_count) {
  std::vector<ReusedEdge> out;
  for_each_edge(triangles, reused_count, [&](uint32_t a, uint32_t b) { out.push_back({a, b}); });
  return out;
}

FillIndex FillIndex::of(std::span<const Triangle> triangles, size_t vertices) {
  std::vector<std::pair<uint64_t, uint64_t>> edges;  // (undirected, directed)
  edges.reserve(triangles.size() * 3);
  for_each_edge(triangles, vertices, [&](uint32_t a, uint32_t b) {
    edges.push_back({undirected_key(a, b), edge_key(a, b)});
  });
  std::sort(edges.begin(), edges.end());
  FillIndex index;
  index.offsets.assign(vertices + 1, 0);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if (j - i == 1) index.boundary.push_back(edges[i].second);
    ++index.offsets[(edges[i].first & 0xffffffffu) + 1];  // at the later end
    i = j;
  }
  std::sort(index.boundary.begin(), index.boundary.end());
  for (size_t v = 0; v < vertices; ++v) index.offsets[v + 1] += index.offsets[v];
  index.lower.resize(index.offsets[vertices]);
  std::vector<uint32_t> at(index.offsets.begin(), index.offsets.end() - 1);
  for (size_t i = 0; i < edges.size(); ++i)
    if (i == 0 || edges[i].first != edges[i - 1].first) {
      const uint64_t k = edges[i].first;
      index.lower[at[k & 0xffffffffu]++] = uint32_t(k >> 32);
    }
  return index;
}

SeamFill fill_seam_gaps(const Mesh& reused, std::span<const ReusedEdge> remainder_edges) {
  const FillIndex index = FillIndex::of(reused.triangles, reused.vertex_count());
  return fill_seam_gaps(FillRegion{reused.positions, index.boundary, index.offsets, index.lower},
                        remainder_edges);
}

SeamFill fill_seam_gaps(const FillRegion& region, std::span<const ReusedEdge> remainder_edges) {
  SeamFill fill;
  const size_t vertices = region.positions.size();
  const std::span<const uint64_t> boundary = region.boundary;
  std::vector<uint64_t> remainder;
  remainder.reserve(remainder_edges.size());
  for (const ReusedEdge& e : remainder_edges)
    if (e[0] != e[1] && e[0] < vertices && e[1] < vertices)
      remainder.push_back(edge_key(e[0], e[1]));
  std::sort(remainder.begin(), remainder.end());
  remainder.erase(std::unique(remainder.begin(), remainder.end()), remainder.end());
  const std::vector<GapEdge> gap = gap_edges(boundary, remainder);
  if (gap.empty()) return fill;

  // The vertices with gap edges, ascending; corner[i]'s edges are gap[begin[i] .. begin[i+1])
  // (ascending by their end), and a cursor per kind points at the first edge of that kind
  // not yet used (every edge is taken at a cursor, so the cursors only move forward).
  std::vector<uint32_t> corner, begin;
  for (uint32_t i = 0; i < gap.size(); ++i)
    if (i == 0 || gap[i].from != gap[i - 1].from) corner.push_back(gap[i].from), begin.push_back(i);
  begin.push_back(uint32_t(gap.size()));
  auto index_of = [&](uint32_t v) {
    const auto it = std::lower_bound(corner.begin(), corner.end(), v);
    return it != corner.end() && *it == v ? uint32_t(it - corner.begin()) : kNone;
  };
  std::vector<std::array<uint32_t, 2>> cursor(corner.size());
  for (size_t i = 0; i < corner.size(); ++i) cursor[i] = {begin[i], begin[i]};
  std::vector<uint8_t> used(gap.size(), 0);
  auto first_of_kind = [&](uint32_t i, int kind) {
    uint32_t& c = cursor[i][size_t(kind)];
    while (c < begin[i + 1] && (used[c] || gap[c].kind != kind)) ++c;
    return c < begin[i + 1] ? c : kNone;
  };
  auto first_unused = [&](uint32_t i) {
    return std::min(first_of_kind(i, 0), first_of_kind(i, 1));
  };

  // The edges a cut may not repeat: the region's and the remainder's among the corners
  // (needed only once a polygon has more than three).
  EarClipper clipper{
      region.positions, {}, {}, 0, kFillWorkBase + kFillWorkFactor * uint64_t(gap.size())};
  auto find_existing = [&] {
    std::vector<uint32_t> corners;  // every end of a gap edge, ascending
    for (const GapEdge& e : gap) corners.push_back(e.from), corners.push_back(e.to);
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    for (uint32_t c : corners) {
      if (size_t(c) + 1 >= region.offsets.size()) continue;
      for (uint32_t k = region.offsets[c]; k < region.offsets[c + 1]; ++k)
        if (std::binary_search(corners.begin(), corners.end(), region.lower[k]))
          clipper.existing.push_back(undirected_key(region.lower[k], c));
    }
    for (uint64_t e : remainder)
      clipper.existing.push_back(undirected_key(uint32_t(e >> 32), uint32_t(e & 0xffffffffu)));
    std::sort(clipper.existing.begin(), clipper.existing.end());
    clipper.existing.erase(std::unique(clipper.existing.begin(), clipper.existing.end()),
                           clipper.existing.end());
  };
  bool existing_found = false;

  for (uint32_t s = 0; s < corner.size(); ++s) {
    const uint32_t start = corner[s];
    for (uint32_t e = first_unused(s); e != kNone; e = first_unused(s)) {
      std::vector<uint32_t> cycle{start};
      for (;;) {
        used[e] = 1;
        const uint32_t v = gap[e].to;
        if (v == start) break;
        cycle.push_back(v);
        // Alternate kinds where there is a choice: that separates polygons meeting at v.
        const uint32_t i = index_of(v);
        if (i != kNone) {
          const uint32_t other = first_of_kind(i, 1 - gap[e].kind);
          e = other != kNone ? other : first_unused(i);
        } else {
          e = kNone;
        }
        if (e == kNone) {
          fill.status = corrupt_stream("seam fill: the gap edges do not close into cycles");
          fill.trouble = std::move(cycle);
          return fill;
        }
      }
      if (cycle.size() < 3) continue;
      if (cycle.size() > 3 && !existing_found) find_existing(), existing_found = true;
      Status st = clipper.clip(cycle, fill.triangles);
      if (!st.ok()) {
        fill.status = std::move(st);
        fill.trouble = std::move(cycle);
        return fill;
      }
    }
  }
  return fill;
}

}  // namespace mc
