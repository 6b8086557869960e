// Preprocessing (thesis ch. 2: §2.1, §2.2, §2.3); see preprocess.h.
//
// Linear-time passes: welding and duplicate-triangle detection use one open-addressing hash
// table keyed by three 32-bit words (position bits, or a sorted index triple); components
// come from a union-find over vertices. Zero area is decided by CGAL's exact, filtered
// collinearity predicate (Epick), so "degenerate" is exact and not a tolerance.
#include "matcher/preprocess.h"

#include "matcher/union_find.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <new>
#include <numeric>
#include <string>

namespace mc::match {
namespace {

using Key = std::array<uint32_t, 3>;

// Open-addressing hash map Key -> uint32_t, linear probing, never resized (sized up front).
class KeyMap {
 public:
  explicit KeyMap(size_t expected) {
    size_t cap = 16;
    while (cap < 2 * expected) cap *= 2;
    slots_.resize(cap);
    mask_ = cap - 1;
  }
  // The value already stored for `key`, or `value` after inserting it.
  uint32_t find_or_insert(const Key& key, uint32_t value) {
    for (size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.value == kNoVertex) {
        s = {key, value};
        return value;
      }
      if (s.key[0] == key[0] && s.key[1] == key[1] && s.key[2] == key[2]) return s.value;
    }
  }

 private:
  struct Slot {
    Key key;
    uint32_t value = kNoVertex;
  };
  static size_t hash(const Key& k) {
    uint64_t h = (uint64_t(k[0]) << 32 | k[1]) * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) + uint64_t(k[2]) * 0xBF58476D1CE4E5B9ull;
    h ^= h >> 31;
    h *= 0x94D049BB133111EBull;
    return size_t(h ^ (h >> 32));
  }
  std::vector<Slot> slots_;
  size_t mask_ = 0;
};

Status validate(std::span<const std::array<float, 3>> positions, std::span<const Tri> triangles) {
  if (positions.size() >= kNoVertex || triangles.size() >= kNoVertex)
    return invalid_argument("preprocess: more than 2^32 - 2 vertices or triangles");
  for (size_t t = 0; t < triangles.size(); ++t)
    for (uint32_t v : triangles[t])
      if (v >= positions.size())
        return invalid_argument("preprocess: triangle " + std::to_string(t) + " uses vertex " +
                                std::to_string(v) + " of " + std::to_string(positions.size()));
  return Status::ok_status();
}

uint32_t float_bits(float x) {
  if (x == 0.0f) x = 0.0f;  // -0 and +0 are the same position
  return std::bit_cast<uint32_t>(x);
}

// canonical[v]: the first input vertex with bitwise the same position.
std::vector<uint32_t> weld(std::span<const std::array<float, 3>> positions, uint64_t& welded) {
  std::vector<uint32_t> canonical(positions.size());
  KeyMap map(positions.size());
  for (uint32_t v = 0; v < positions.size(); ++v) {
    const auto& p = positions[v];
    canonical[v] = map.find_or_insert({float_bits(p[0]), float_bits(p[1]), float_bits(p[2])}, v);
    welded += canonical[v] != v;
  }
  return canonical;
}

bool finite(const std::array<float, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// Exact: a double-precision cross product decides when it is clearly non-zero (its rounding
// error is far below the threshold); only near-zero cases go to CGAL's exact predicate.
bool zero_area(std::span<const std::array<float, 3>> positions, const Tri& t) {
  const auto& a = positions[t[0]];
  const auto& b = positions[t[1]];
  const auto& c = positions[t[2]];
  auto diff = [](const std::array<float, 3>& p, const std::array<float, 3>& q) {
    return Vec3(double(p[0]) - q[0], double(p[1]) - q[1], double(p[2]) - q[2]);
  };
  const Vec3 ab = diff(b, a), ac = diff(c, a);
  const double bound = 1e-12 * ab.cwiseAbs().maxCoeff() * ac.cwiseAbs().maxCoeff();
  if (ab.cross(ac).cwiseAbs().maxCoeff() > bound) return false;
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  auto pt = [&](const std::array<float, 3>& p) { return K::Point_3(p[0], p[1], p[2]); };
  return CGAL::collinear(pt(a), pt(b), pt(c));
}

struct Kept {
  std::vector<Tri> triangles;  // in canonical (input) vertex ids
  std::vector<uint32_t> source;
};

Kept filter_triangles(std::span<const std::array<float, 3>> positions,
                      std::span<const Tri> triangles, const std::vector<uint32_t>& canonical,
                      PreprocessResult& r) {
  Kept kept;
  kept.triangles.reserve(triangles.size());
  kept.source.reserve(triangles.size());
  KeyMap seen(triangles.size());
  for (uint32_t i = 0; i < triangles.size(); ++i) {
    const Tri& in = triangles[i];
    if (!finite(positions[in[0]]) || !finite(positions[in[1]]) || !finite(positions[in[2]])) {
      ++r.nonfinite_triangles;
      continue;
    }
    const Tri t{canonical[in[0]], canonical[in[1]], canonical[in[2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || zero_area(positions, t)) {
      ++r.degenerate_triangles;
      continue;
    }
    Key key = t;
    std::sort(key.begin(), key.end());
    if (seen.find_or_insert(key, i) != i) {
      ++r.duplicate_triangles;
      continue;
    }
    kept.triangles.push_back(t);
    kept.source.push_back(i);
  }
  return kept;
}

// Component id per kept triangle, numbered by first triangle; vertex count per component.
uint32_t label_components(const Kept& kept, size_t vertex_count, std::vector<uint32_t>& label,
                          std::vector<uint32_t>& vertices_per_component) {
  UnionFind uf(vertex_count);
  for (const Tri& t : kept.triangles) {
    uf.unite(t[0], t[1]);
    uf.unite(t[0], t[2]);
  }
  std::vector<uint32_t> root_id(vertex_count, kNoVertex);
  std::vector<uint8_t> counted(vertex_count, 0);
  uint32_t count = 0;
  label.resize(kept.triangles.size());
  vertices_per_component.clear();
  for (size_t i = 0; i < kept.triangles.size(); ++i) {
    const uint32_t root = uf.find(kept.triangles[i][0]);
    if (root_id[root] == kNoVertex) {
      root_id[root] = count++;
      vertices_per_component.push_back(0);
    }
    label[i] = root_id[root];
    for (uint32_t v : kept.triangles[i])
      if (!counted[v]) {
        counted[v] = 1;
        ++vertices_per_component[label[i]];
      }
  }
  return count;
}

// Drops components under the cleaning threshold and renumbers the rest; returns their count.
uint32_t clean(const PreprocessOptions& options, const std::vector<uint32_t>& vertices_per_comp,
               Kept& kept, std::vector<uint32_t>& label, PreprocessResult& r) {
  std::vector<uint32_t> new_id(vertices_per_comp.size(), kNoVertex);
  uint32_t count = 0;
  for (size_t c = 0; c < vertices_per_comp.size(); ++c) {
    if (vertices_per_comp[c] >= options.min_component_vertices) {
      new_id[c] = count++;
    } else {
      ++r.removed_components;
    }
  }
  size_t out = 0;
  for (size_t i = 0; i < kept.triangles.size(); ++i) {
    if (new_id[label[i]] == kNoVertex) {
      ++r.removed_triangles;
      continue;
    }
    kept.triangles[out] = kept.triangles[i];
    kept.source[out] = kept.source[i];
    label[out++] = new_id[label[i]];
  }
  kept.triangles.resize(out);
  kept.source.resize(out);
  label.resize(out);
  return count;
}

// Compacts to referenced vertices (first reference order) and fills vertex_map.
void build_surface(std::span<const std::array<float, 3>> positions,
                   const std::vector<uint32_t>& canonical, Kept& kept, PreprocessResult& r) {
  std::vector<uint32_t> compact(positions.size(), kNoVertex);
  Surface& s = r.surface;
  for (Tri& t : kept.triangles)
    for (uint32_t& v : t) {
      if (compact[v] == kNoVertex) {
        compact[v] = uint32_t(s.positions.size());
        const auto& p = positions[v];
        s.positions.emplace_back(p[0], p[1], p[2]);
      }
      v = compact[v];
    }
  s.triangles = std::move(kept.triangles);
  r.source_triangle = std::move(kept.source);
  r.vertex_map.resize(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) r.vertex_map[v] = compact[canonical[v]];
}

PreprocessResult run(std::span<const std::array<float, 3>> positions,
                     std::span<const Tri> triangles, const PreprocessOptions& options) {
  PreprocessResult r;
  const std::vector<uint32_t> canonical = weld(positions, r.welded_vertices);
  Kept kept = filter_triangles(positions, triangles, canonical, r);
  std::vector<uint32_t> label, vertices_per_component;
  label_components(kept, positions.size(), label, vertices_per_component);
  const uint32_t count = clean(options, vertices_per_component, kept, label, r);
  build_surface(positions, canonical, kept, r);
  r.triangle_component = std::move(label);
  r.components = check_manifold_per_label(r.surface.triangles, r.surface.vertex_count(),
                                          r.triangle_component, count);
  return r;
}

}  // namespace

StatusOr<PreprocessResult> preprocess(std::span<const std::array<float, 3>> positions,
                                      std::span<const Tri> triangles,
                                      const PreprocessOptions& options) {
  MC_RETURN_IF_ERROR(validate(positions, triangles));
  try {
    return run(positions, triangles, options);
  } catch (const std::bad_alloc&) {
    return limit_exceeded("preprocess: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("preprocess: ") + e.what());
  }
}

}  // namespace mc::match
