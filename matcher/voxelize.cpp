// Voxelization (thesis §3.1, eqs. 3.1-3.2): exact column crossings, six-ray parity vote,
// shell voxels by triangle-box overlap. See voxelize.h for the method and its sources.
#include "matcher/voxelize.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

namespace mc::match {
namespace {

// Column centre lines sit at fine-cell centres shifted by a small irrational fraction of a
// cell, so that meshes whose vertices lie on a regular grid (marching-cubes output) almost
// never put a vertex exactly on a column; exact edge hits are settled by the shared-edge rule.
constexpr double kJitter[3] = {0.000618034, 0.000414214, 0.000732051};

// Crossings of the fine columns along one axis: column (i, j) (i along axis+1, j along
// axis+2) holds the sorted positions, in fine-cell units, where the surface crosses it.
// Only the columns over the surface's bounding box are stored; the others are empty.
struct Columns {
  int axis = 0;
  int u0 = 0, v0 = 0;    // first stored column per perpendicular axis
  int n_u = 0, n_v = 0;  // stored columns per perpendicular axis
  std::vector<uint32_t> offsets;
  std::vector<float> t;
  std::span<const float> of(int i, int j) const {
    i -= u0;
    j -= v0;
    if (i < 0 || j < 0 || i >= n_u || j >= n_v) return {};
    const size_t c = size_t(i) + size_t(n_u) * size_t(j);
    return {t.data() + offsets[c], t.data() + offsets[c + 1]};
  }
};

// The ray families in use: x only for closed meshes (one direction's parity is then exact),
// x, y and z otherwise.
struct Rays {
  std::array<Columns, 3> cols;
  int axes = 3;
};

struct Frame {
  Vec3 origin;
  double fine = 0.0;  // fine cell edge
  std::array<int, 3> fine_dims{};
  // Position of p along axis a in fine-cell units, shifted so sample i sits at i.
  double unit(const Vec3& p, int a) const { return (p[a] - origin[a]) / fine - 0.5 - kJitter[a]; }
};

Status validate(const Surface& s, const VoxelizeOptions& o) {
  if (o.coarse_cells < 1 || o.fine_per_coarse < 1 || o.fine_per_coarse > 64 || o.padding < 0 ||
      !(o.voxel_size >= 0.0) || !std::isfinite(o.voxel_size))
    return invalid_argument("voxelize: coarse_cells and fine_per_coarse (<= 64) must be >= 1, "
                            "padding >= 0, voxel_size finite and >= 0");
  return check_surface(s);
}

StatusOr<VoxelGrid> make_grid(const Surface& s, const VoxelizeOptions& o) {
  const auto [lo, hi] = used_bounds(s);
  const Vec3 extent = hi - lo;
  double h = o.voxel_size;
  if (h == 0.0) h = extent.maxCoeff() / o.coarse_cells;
  if (!(h > 0.0)) return bad_input("voxelize: the surface has an empty bounding box");
  VoxelGrid g;
  g.voxel_size = h;
  g.fine_per_coarse = o.fine_per_coarse;
  g.padding = o.padding;
  uint64_t count = 1;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil(extent[a] / h - 1e-9);
    if (!(cells < 1e6)) return limit_exceeded("voxelize: grid too large; raise voxel_size");
    g.dims[a] = std::max(1, int(cells)) + 2 * o.padding;
    g.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * h * g.dims[a];
    count *= uint64_t(g.dims[a]);
    if (uint64_t(g.dims[a]) * uint64_t(o.fine_per_coarse) >= (uint64_t(1) << 24))
      return limit_exceeded("voxelize: fine grid exceeds 2^24 cells per axis");
  }
  if (count > o.max_coarse_voxels)
    return limit_exceeded("voxelize: " + std::to_string(count) + " coarse voxels exceed the limit");
  g.alpha.assign(count, 0.0f);
  return g;
}

// --- Shell: exact triangle / box overlap (separating axis theorem). ---

bool axis_separates(const Vec3& axis, const Vec3& v0, const Vec3& v1, const Vec3& v2,
                    const Vec3& half) {
  const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
  const double r = half.cwiseProduct(axis.cwiseAbs()).sum();
  return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}

// True when the triangle (already relative to the box centre) meets the box [-half, half].
bool triangle_meets_box(const Vec3& v0, const Vec3& v1, const Vec3& v2, const Vec3& half) {
  const Vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  for (int a = 0; a < 3; ++a) {
    const Vec3 axis = Vec3::Unit(a);
    if (axis_separates(axis, v0, v1, v2, half)) return false;
    for (const Vec3& edge : e)
      if (axis_separates(axis.cross(edge), v0, v1, v2, half)) return false;
  }
  const Vec3 n = e[0].cross(e[1]);
  const double r = half.cwiseProduct(n.cwiseAbs()).sum();
  return std::abs(n.dot(v0)) <= r;
}

// Integer voxel range [lo, hi] that the triangle's bounding box touches.
void voxel_range(const VoxelGrid& g, const Surface& s, uint32_t t, std::array<int, 3>& lo,
                 std::array<int, 3>& hi) {
  for (int a = 0; a < 3; ++a) {
    const double mn = std::min({s.corner(t, 0)[a], s.corner(t, 1)[a], s.corner(t, 2)[a]});
    const double mx = std::max({s.corner(t, 0)[a], s.corner(t, 1)[a], s.corner(t, 2)[a]});
    // Widened by a hair so that a triangle on a voxel boundary is tested against both sides.
    const double u0 = (mn - g.origin[a]) / g.voxel_size - 1e-7;
    const double u1 = (mx - g.origin[a]) / g.voxel_size + 1e-7;
    lo[a] = std::clamp(int(std::floor(u0)), 0, g.dims[a] - 1);
    hi[a] = std::clamp(int(std::floor(u1)), 0, g.dims[a] - 1);
  }
}

Status find_shell(const Surface& s, const VoxelizeOptions& o, VoxelGrid& g) {
  uint64_t candidates = 0;
  std::array<int, 3> lo{}, hi{};
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    voxel_range(g, s, t, lo, hi);
    candidates += uint64_t(hi[0] - lo[0] + 1) * uint64_t(hi[1] - lo[1] + 1) *
                  uint64_t(hi[2] - lo[2] + 1);
  }
  if (candidates > o.max_shell_entries)
    return limit_exceeded("voxelize: " + std::to_string(candidates) +
                          " triangle-voxel candidates exceed the limit");
  std::vector<std::pair<uint32_t, uint32_t>> hits;  // (voxel, triangle)
  const Vec3 half = Vec3::Constant(0.5 * g.voxel_size * (1.0 + 1e-7));
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    voxel_range(g, s, t, lo, hi);
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const size_t v = g.index(x, y, z);
          const Vec3 c = g.center(v);
          if (triangle_meets_box(s.corner(t, 0) - c, s.corner(t, 1) - c, s.corner(t, 2) - c, half))
            hits.emplace_back(uint32_t(v), t);
        }
  }
  std::sort(hits.begin(), hits.end());
  g.shell_triangles.offsets.push_back(0);
  for (size_t i = 0; i < hits.size(); ++i) {
    if (i == 0 || hits[i].first != hits[i - 1].first) {
      if (i > 0) g.shell_triangles.offsets.push_back(uint32_t(i));
      g.shell.push_back(hits[i].first);
    }
    g.shell_triangles.items.push_back(hits[i].second);
  }
  if (!hits.empty()) g.shell_triangles.offsets.push_back(uint32_t(hits.size()));
  return Status();
}

// --- Columns: scan conversion of every triangle onto the columns of one axis. ---

// One edge of a projected triangle, evaluated from its lower vertex index so that the two
// triangles of a shared edge compute exactly negated edge functions.
struct Edge {
  double ax = 0, ay = 0, dx = 0, dy = 0;
  double sign = 1;  // +1 when the triangle runs along the edge from the lower index
  bool claims = false;  // shared-edge rule: which side owns a column exactly on the edge
  double eval(double x, double y) const { return sign * (dx * (y - ay) - dy * (x - ax)); }
};

Edge make_edge(const double* p, const double* q, uint32_t ip, uint32_t iq, double orient) {
  const bool swapped = ip > iq;
  const double* a = swapped ? q : p;
  const double* b = swapped ? p : q;
  Edge e;
  e.ax = a[0];
  e.ay = a[1];
  e.dx = b[0] - a[0];
  e.dy = b[1] - a[1];
  e.sign = swapped ? -1.0 : 1.0;
  // Of the two triangles on either side of the edge exactly one claims a column on it.
  const bool top_left = e.dy > 0 || (e.dy == 0 && e.dx < 0);
  e.claims = (top_left ? 1.0 : -1.0) * e.sign * orient > 0;
  return e;
}

template <typename Emit>
void rasterize(const Surface& s, const Frame& f, uint32_t t, const Columns& col, Emit&& emit) {
  const int axis = col.axis;
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  double P[3][2], depth[3];
  for (int k = 0; k < 3; ++k) {
    const Vec3 c = s.corner(t, k);
    P[k][0] = f.unit(c, ua);
    P[k][1] = f.unit(c, va);
    depth[k] = f.unit(c, axis);
  }
  const double orient =
      (P[1][0] - P[0][0]) * (P[2][1] - P[0][1]) - (P[1][1] - P[0][1]) * (P[2][0] - P[0][0]);
  if (orient == 0.0) return;  // edge-on: the neighbours' crossings cover it
  const double sign = orient > 0 ? 1.0 : -1.0;
  const Tri& idx = s.triangles[t];
  Edge e[3];
  for (int k = 0; k < 3; ++k) {  // edge opposite corner k
    const int a = (k + 1) % 3, b = (k + 2) % 3;
    e[k] = make_edge(P[a], P[b], idx[size_t(a)], idx[size_t(b)], sign);
  }
  const int i0 = std::max(col.u0, int(std::ceil(std::min({P[0][0], P[1][0], P[2][0]}))));
  const int i1 =
      std::min(col.u0 + col.n_u - 1, int(std::floor(std::max({P[0][0], P[1][0], P[2][0]}))));
  const int j0 = std::max(col.v0, int(std::ceil(std::min({P[0][1], P[1][1], P[2][1]}))));
  const int j1 =
      std::min(col.v0 + col.n_v - 1, int(std::floor(std::max({P[0][1], P[1][1], P[2][1]}))));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      double w[3];
      bool inside = true;
      for (int k = 0; k < 3 && inside; ++k) {
        w[k] = e[k].eval(i, j);
        const double sw = sign * w[k];
        inside = sw > 0 || (sw == 0 && e[k].claims);
      }
      if (!inside) continue;
      const double sum = w[0] + w[1] + w[2];
      emit(i - col.u0, j - col.v0, float((w[0] * depth[0] + w[1] * depth[1] + w[2] * depth[2]) / sum));
    }
}

StatusOr<Columns> build_columns(const Surface& s, const Frame& f, const Vec3& lo, const Vec3& hi,
                                int axis, uint64_t limit) {
  Columns c;
  c.axis = axis;
  const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
  c.u0 = std::max(0, int(std::floor(f.unit(lo, ua))));
  c.v0 = std::max(0, int(std::floor(f.unit(lo, va))));
  c.n_u = std::min(f.fine_dims[size_t(ua)] - 1, int(std::ceil(f.unit(hi, ua)))) - c.u0 + 1;
  c.n_v = std::min(f.fine_dims[size_t(va)] - 1, int(std::ceil(f.unit(hi, va)))) - c.v0 + 1;
  const size_t n = size_t(c.n_u) * size_t(c.n_v);
  if (n > limit) return limit_exceeded("voxelize: fine columns exceed the crossing limit");
  std::vector<std::pair<uint32_t, float>> hits;
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    rasterize(s, f, t, c, [&](int i, int j, float d) {
      hits.emplace_back(uint32_t(size_t(i) + size_t(c.n_u) * size_t(j)), d);
    });
    if (hits.size() > limit) return limit_exceeded("voxelize: column crossings exceed the limit");
  }
  c.offsets.assign(n + 1, 0);
  for (const auto& h : hits) ++c.offsets[h.first + 1];
  std::partial_sum(c.offsets.begin(), c.offsets.end(), c.offsets.begin());
  c.t.resize(hits.size());
  std::vector<uint32_t> fill(c.offsets.begin(), c.offsets.end() - 1);
  for (const auto& h : hits) c.t[fill[h.first]++] = h.second;
  for (size_t k = 0; k < n; ++k)
    if (c.offsets[k + 1] - c.offsets[k] > 1)
      std::sort(c.t.begin() + c.offsets[k], c.t.begin() + c.offsets[k + 1]);
  return c;
}

// --- α: votes of the six half-rays. ---

// Every undirected edge in exactly two triangles (orientation is not needed for parity).
bool is_closed(const Surface& s) {
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  edges.reserve(3 * s.triangle_count());
  for (const Tri& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a == b) return false;
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size(); i += 2)
    if (i + 1 >= edges.size() || edges[i] != edges[i + 1] ||
        (i + 2 < edges.size() && edges[i + 2] == edges[i]))
      return false;
  return true;
}

// Votes (0..2) of the two half-rays of a column from sample position `pos`.
int column_votes(std::span<const float> col, float pos) {
  const size_t before = size_t(std::lower_bound(col.begin(), col.end(), pos) - col.begin());
  return int(before & 1) + int((col.size() - before) & 1);
}

// Majority of the 2 * axes half-rays; a tie counts half.
float vote_to_alpha(int votes, int axes) {
  return votes > axes ? 1.0f : (votes == axes ? 0.5f : 0.0f);
}

// Inside samples of the n samples base..base+n-1 of one column for its left half-rays and
// for its right half-rays (a crossing at t toggles the samples after it).
std::pair<int, int> column_inside(std::span<const float> col, int base, int n) {
  size_t k = size_t(std::lower_bound(col.begin(), col.end(), float(base)) - col.begin());
  int inside = 0, parity = int(k & 1), from = 0;
  for (; k < col.size() && col[k] < float(base + n - 1); ++k) {
    const int at = std::clamp(int(std::floor(col[k])) + 1 - base, 0, n);
    if (parity) inside += at - from;
    from = at;
    parity ^= 1;
  }
  if (parity) inside += n - from;
  return {inside, (col.size() & 1) ? n - inside : inside};
}

// Inside samples of a shell voxel per half-ray family (±x, ±y, ±z); when all six agree the
// voxel needs no per-sample vote (always so for closed meshes).
bool families_agree(const Rays& rays, const std::array<int, 3>& v, int n, int* count) {
  const std::array<Columns, 3>& cols = rays.cols;
  int sums[6] = {0, 0, 0, 0, 0, 0};
  for (int a = 0; a < rays.axes; ++a) {
    const int ua = (a + 1) % 3, va = (a + 2) % 3;
    for (int jv = 0; jv < n; ++jv)
      for (int iu = 0; iu < n; ++iu) {
        const auto [l, r] = column_inside(cols[size_t(a)].of(v[ua] * n + iu, v[va] * n + jv),
                                          v[size_t(a)] * n, n);
        sums[2 * a] += l;
        sums[2 * a + 1] += r;
      }
  }
  *count = sums[0];
  return std::all_of(sums, sums + 2 * rays.axes, [&](int x) { return x == sums[0]; });
}

// All fine samples of one shell voxel: votes accumulated per sample, then the majority.
float shell_alpha(const Rays& rays, const std::array<int, 3>& v, int n,
                  std::vector<uint8_t>& votes) {
  const std::array<Columns, 3>& cols = rays.cols;
  int agreed = 0;
  if (families_agree(rays, v, n, &agreed)) return float(double(agreed) / (double(n) * n * n));
  votes.assign(size_t(n) * n * n, 0);
  for (int a = 0; a < rays.axes; ++a) {
    const int ua = (a + 1) % 3, va = (a + 2) % 3;
    const int base[3] = {v[0] * n, v[1] * n, v[2] * n};
    for (int jv = 0; jv < n; ++jv)
      for (int iu = 0; iu < n; ++iu) {
        const std::span<const float> col = cols[size_t(a)].of(base[ua] + iu, base[va] + jv);
        size_t k = size_t(std::lower_bound(col.begin(), col.end(), float(base[a])) - col.begin());
        int local[3];
        local[ua] = iu;
        local[va] = jv;
        for (int s = 0; s < n; ++s) {
          const float pos = float(base[a] + s);
          while (k < col.size() && col[k] < pos) ++k;
          local[a] = s;
          votes[size_t(local[0]) + size_t(n) * (size_t(local[1]) + size_t(n) * local[2])] +=
              uint8_t((k & 1) + ((col.size() - k) & 1));
        }
      }
  }
  double sum = 0.0;
  for (uint8_t x : votes) sum += vote_to_alpha(x, rays.axes);
  return float(sum / double(votes.size()));
}

float sample_alpha(const Rays& rays, const std::array<int, 3>& fine) {
  int votes = 0;
  for (int a = 0; a < rays.axes; ++a)
    votes += column_votes(rays.cols[size_t(a)].of(fine[(a + 1) % 3], fine[(a + 2) % 3]),
                          float(fine[size_t(a)]));
  return vote_to_alpha(votes, rays.axes);
}

void fill_alpha(const Rays& rays, VoxelGrid& g) {
  const int n = g.fine_per_coarse;
  std::vector<uint8_t> is_shell(g.voxel_count(), 0);
  for (uint32_t v : g.shell) is_shell[v] = 1;
  std::vector<uint8_t> votes;
  for (size_t v = 0; v < g.voxel_count(); ++v) {
    const std::array<int, 3> c = g.coords(v);
    if (is_shell[v]) {
      g.alpha[v] = shell_alpha(rays, c, n, votes);
    } else {
      g.alpha[v] = sample_alpha(rays, {c[0] * n + n / 2, c[1] * n + n / 2, c[2] * n + n / 2});
    }
  }
}

}  // namespace

bool VoxelGrid::locate(const Vec3& p, std::array<int, 3>* out) const {
  for (int a = 0; a < 3; ++a) {
    const double u = std::floor((p[a] - origin[a]) / voxel_size);
    if (!(u >= 0 && u < dims[a])) return false;
    (*out)[size_t(a)] = int(u);
  }
  return true;
}

Status check_surface(const Surface& s) {
  if (s.triangles.empty()) return invalid_argument("the surface has no triangles");
  for (const Tri& t : s.triangles)
    for (uint32_t v : t)
      if (v >= s.vertex_count()) return bad_input("triangle index past the vertices");
  for (const Vec3& p : s.positions)
    if (!p.allFinite()) return bad_input("non-finite vertex coordinate");
  return Status();
}

std::pair<Vec3, Vec3> used_bounds(const Surface& s) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const Tri& t : s.triangles)
    for (uint32_t v : t) {
      lo = lo.cwiseMin(s.positions[v]);
      hi = hi.cwiseMax(s.positions[v]);
    }
  return {lo, hi};
}

namespace {

StatusOr<VoxelGrid> voxelize_unguarded(const Surface& s, const VoxelizeOptions& options) {
  MC_RETURN_IF_ERROR(validate(s, options).with_context("voxelize"));
  MC_ASSIGN_OR_RETURN(VoxelGrid g, make_grid(s, options));
  MC_RETURN_IF_ERROR(find_shell(s, options, g));
  Frame f;
  f.origin = g.origin;
  f.fine = g.voxel_size / g.fine_per_coarse;
  for (int a = 0; a < 3; ++a) f.fine_dims[size_t(a)] = g.dims[a] * g.fine_per_coarse;
  const auto [lo, hi] = used_bounds(s);
  Rays rays;
  rays.axes = is_closed(s) ? 1 : 3;
  uint64_t budget = options.max_crossings;
  for (int a = 0; a < rays.axes; ++a) {
    MC_ASSIGN_OR_RETURN(rays.cols[size_t(a)], build_columns(s, f, lo, hi, a, budget));
    budget -= rays.cols[size_t(a)].t.size();
  }
  fill_alpha(rays, g);
  return g;
}

}  // namespace

StatusOr<VoxelGrid> voxelize(const Surface& s, const VoxelizeOptions& options) {
  try {
    return voxelize_unguarded(s, options);
  } catch (const std::bad_alloc&) {
    return limit_exceeded("voxelize: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("voxelize: ") + e.what());
  }
}

}  // namespace mc::match
