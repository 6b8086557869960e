// Laplacian alignment of parametrizations (thesis §4.2, eqs. 4.3-4.13; Sorkine et al. 2004).
// Unknowns are laid out X = (x_0..x_{n-1}, y_0..y_{n-1}). For vertex i with ring K = {i} ∪ N_i
// the 2D similarity w_i = (s, h, tx, ty) minimises eq. 4.7, w_i = (A_i^T A_i)^{-1} A_i^T b_i
// (4.13) with rows [v_kx, -v_ky, 1, 0] and [v_ky, v_kx, 0, 1] per k in K, b_i = the unknown
// positions v'_k. So s and h are linear in X, and so is T_i δ_i - L(v'_i) (4.6).
#include "matcher/laplacian_align.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

namespace mc::match {
namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

// Rows 2i (x) and 2i+1 (y) of the energy (4.6) for vertex i, from the rest shape `rest`.
void add_vertex_rows(uint32_t i, std::span<const uint32_t> ring, std::span<const Vec2> rest,
                     int n, Triplets& m) {
  const size_t k_count = ring.size() + 1;
  auto ring_vertex = [&](size_t k) { return k == 0 ? i : ring[k - 1]; };
  Eigen::MatrixXd a(2 * k_count, 4);
  for (size_t k = 0; k < k_count; ++k) {
    const Vec2& v = rest[ring_vertex(k)];
    a.row(long(2 * k)) << v.x(), -v.y(), 1.0, 0.0;
    a.row(long(2 * k + 1)) << v.y(), v.x(), 0.0, 1.0;
  }
  // P = (A^T A)^{-1} A^T; rows 0 (s) and 1 (h) are what T_i δ_i needs.
  const Eigen::MatrixXd p = (a.transpose() * a).ldlt().solve(a.transpose());
  Vec2 delta = rest[i];
  for (uint32_t j : ring) delta -= rest[j] / double(ring.size());
  const int rx = int(2 * i), ry = int(2 * i + 1);
  for (size_t k = 0; k < k_count; ++k) {
    const int cx = int(ring_vertex(k)), cy = cx + n;
    const double sx = p(0, long(2 * k)), sy = p(0, long(2 * k + 1));
    const double hx = p(1, long(2 * k)), hy = p(1, long(2 * k + 1));
    // x row: s δx - h δy ; y row: h δx + s δy.
    m.emplace_back(rx, cx, sx * delta.x() - hx * delta.y());
    m.emplace_back(rx, cy, sy * delta.x() - hy * delta.y());
    m.emplace_back(ry, cx, hx * delta.x() + sx * delta.y());
    m.emplace_back(ry, cy, hy * delta.x() + sy * delta.y());
  }
  // Minus the uniform Laplacian L(v'_i) = v'_i - mean of neighbours (4.4).
  m.emplace_back(rx, int(i), -1.0);
  m.emplace_back(ry, int(i) + n, -1.0);
  for (uint32_t j : ring) {
    m.emplace_back(rx, int(j), 1.0 / double(ring.size()));
    m.emplace_back(ry, int(j) + n, 1.0 / double(ring.size()));
  }
}

// One hard-constrained solve: the free vertices minimise |M X|^2 with anchors fixed.
StatusOr<std::vector<Vec2>> solve_once(std::span<const Vec2> rest, const Adjacency& nb,
                                       std::span<const uint32_t> anchors,
                                       std::span<const Vec2> goals) {
  const int n = int(rest.size());
  Triplets trip;
  for (uint32_t i = 0; i < uint32_t(n); ++i)
    if (!nb.of(i).empty()) add_vertex_rows(i, nb.of(i), rest, n, trip);
  Eigen::SparseMatrix<double> m(2 * n, 2 * n);
  m.setFromTriplets(trip.begin(), trip.end());
  // Column selection: anchored columns move to the right-hand side.
  std::vector<int> free_index(size_t(2 * n), -1);
  Eigen::VectorXd fixed = Eigen::VectorXd::Zero(2 * n);
  for (size_t k = 0; k < anchors.size(); ++k) {
    fixed(anchors[k]) = goals[k].x();
    fixed(anchors[k] + n) = goals[k].y();
    free_index[anchors[k]] = free_index[anchors[k] + size_t(n)] = -2;
  }
  int f = 0;
  Triplets sel;
  for (int c = 0; c < 2 * n; ++c)
    if (free_index[size_t(c)] == -1) sel.emplace_back(c, f, 1.0), free_index[size_t(c)] = f++;
  std::vector<Vec2> out(rest.begin(), rest.end());
  for (size_t k = 0; k < anchors.size(); ++k) out[anchors[k]] = goals[k];
  if (f == 0) return out;
  Eigen::SparseMatrix<double> s(2 * n, f);
  s.setFromTriplets(sel.begin(), sel.end());
  const Eigen::SparseMatrix<double> mf = m * s;
  const Eigen::SparseMatrix<double> normal = mf.transpose() * mf;
  const Eigen::VectorXd rhs = -(mf.transpose() * (m * fixed));
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
  if (solver.info() != Eigen::Success) return internal_error("laplacian_align: singular system");
  const Eigen::VectorXd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite())
    return internal_error("laplacian_align: solve failed");
  for (int v = 0; v < n; ++v) {
    if (free_index[size_t(v)] >= 0) out[size_t(v)].x() = x(free_index[size_t(v)]);
    if (free_index[size_t(v + n)] >= 0) out[size_t(v)].y() = x(free_index[size_t(v + n)]);
  }
  return out;
}

// Fallback: convex-combination map (Floater 2003 mean-value weights computed on the planar
// rest shape) with the anchors fixed. It reproduces the rest shape when the anchors do not
// move and is injective whenever the anchor polygon is convex (Tutte/Floater).
StatusOr<std::vector<Vec2>> mean_value_embedding(std::span<const Vec2> rest,
                                                 std::span<const Tri> tris,
                                                 std::span<const uint32_t> anchors,
                                                 std::span<const Vec2> targets) {
  std::vector<Vec2> out(rest.begin(), rest.end());
  std::vector<uint8_t> fixed(rest.size(), 0);
  for (size_t k = 0; k < anchors.size(); ++k) fixed[anchors[k]] = 1, out[anchors[k]] = targets[k];
  const CornerWeights weights = [&](uint32_t i, uint32_t j, uint32_t l) -> std::array<double, 2> {
    const Vec2 e1 = rest[j] - rest[i], e2 = rest[l] - rest[i];
    const double cross = std::abs(e1.x() * e2.y() - e1.y() * e2.x());
    const double denom = e1.norm() * e2.norm() + e1.dot(e2);
    const double tan_half = denom > 0.0 ? cross / denom : 1e12;
    return {tan_half / std::max(e1.norm(), 1e-300), tan_half / std::max(e2.norm(), 1e-300)};
  };
  return barycentric_embedding(std::move(out), fixed, tris, weights,
                               "laplacian_align fallback");
}

uint32_t count_flipped(std::span<const Vec2> uv, std::span<const Tri> tris) {
  uint32_t flipped = 0;
  for (const Tri& t : tris)
    if (!(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]) > 0.0)) ++flipped;
  return flipped;
}

// `steps` solves, the anchors moving 1/steps of their displacement each time.
StatusOr<std::vector<Vec2>> solve_in_steps(std::span<const Vec2> uv, const Adjacency& nb,
                                           std::span<const uint32_t> anchors,
                                           std::span<const Vec2> targets, int steps) {
  std::vector<Vec2> cur(uv.begin(), uv.end());
  std::vector<Vec2> goals(anchors.size());
  for (int step = 1; step <= steps; ++step) {
    const double t = double(step) / double(steps);
    for (size_t k = 0; k < anchors.size(); ++k)
      goals[k] = (1.0 - t) * uv[anchors[k]] + t * targets[k];
    MC_ASSIGN_OR_RETURN(cur, solve_once(cur, nb, anchors, goals));
  }
  return cur;
}

Status check_inputs(std::span<const Vec2> uv, std::span<const Tri> triangles,
                    std::span<const uint32_t> anchors, std::span<const Vec2> targets) {
  if (anchors.size() != targets.size())
    return invalid_argument("laplacian_align: anchors and targets differ in count");
  if (anchors.size() < 2) return invalid_argument("laplacian_align: needs at least two anchors");
  for (const Tri& t : triangles)
    for (uint32_t v : t)
      if (v >= uv.size()) return invalid_argument("laplacian_align: triangle index out of range");
  std::vector<char> seen(uv.size(), 0);
  for (size_t k = 0; k < anchors.size(); ++k) {
    if (anchors[k] >= uv.size()) return invalid_argument("laplacian_align: anchor out of range");
    if (seen[anchors[k]]++) return invalid_argument("laplacian_align: duplicate anchor");
    if (!targets[k].allFinite()) return invalid_argument("laplacian_align: non-finite target");
  }
  for (const Vec2& p : uv)
    if (!p.allFinite()) return invalid_argument("laplacian_align: non-finite coordinates");
  return Status::ok_status();
}

}  // namespace

StatusOr<AlignResult> laplacian_align(std::span<const Vec2> uv, std::span<const Tri> triangles,
                                      std::span<const uint32_t> anchors,
                                      std::span<const Vec2> targets, const AlignOptions& options) {
  try {
    MC_RETURN_IF_ERROR(check_inputs(uv, triangles, anchors, targets));
    Surface graph;  // only the connectivity is used
    graph.positions.resize(uv.size());
    graph.triangles.assign(triangles.begin(), triangles.end());
    const Adjacency nb = vertex_neighbours(graph);
    AlignResult best;
    for (int steps = 1; steps <= std::max(1, options.max_steps); steps *= 2) {
      MC_ASSIGN_OR_RETURN(std::vector<Vec2> out, solve_in_steps(uv, nb, anchors, targets, steps));
      const uint32_t flipped = count_flipped(out, triangles);
      if (best.uv.empty() || flipped < best.flipped) best = {std::move(out), steps, flipped, 0.0};
      if (best.flipped == 0) break;
    }
    if (best.flipped > 0 && options.fallback_embedding) {
      MC_ASSIGN_OR_RETURN(std::vector<Vec2> out,
                          mean_value_embedding(uv, triangles, anchors, targets));
      const uint32_t flipped = count_flipped(out, triangles);
      if (flipped < best.flipped) best = {std::move(out), 0, flipped, 0.0};
    }
    for (size_t k = 0; k < anchors.size(); ++k)
      best.max_anchor_error =
          std::max(best.max_anchor_error, (best.uv[anchors[k]] - targets[k]).norm());
    return best;
  } catch (const std::exception& e) {
    return internal_error(std::string("laplacian_align: ") + e.what());
  }
}

}  // namespace mc::match
