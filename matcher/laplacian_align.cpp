// Laplacian alignment of parametrizations (thesis §4.2, eqs. 4.3-4.13; Sorkine et al. 2004).
// For vertex i with ring K = {i} ∪ N_i the 2D similarity w_i = (s, h, tx, ty) minimises eq.
// 4.7, w_i = (A_i^T A_i)^{-1} A_i^T b_i (4.13) with rows [v_kx, -v_ky, 1, 0] and
// [v_ky, v_kx, 0, 1] per k in K, b_i = the unknown positions v'_k. So s and h are linear in
// the unknowns, and so is T_i δ_i - L(v'_i) (4.6). The solve works in complex coordinates
// z = x + i y, where that fit has a closed form (see add_vertex_row).
#include "matcher/laplacian_align.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <complex>
#include <exception>
#include <string>

namespace mc::match {
namespace {

using Complex = std::complex<double>;
using Triplets = std::vector<Eigen::Triplet<Complex>>;

// In complex notation z = x + i y the similarity of eq. 4.9, [[s, -h], [h, s]] plus a
// translation, is z -> a z + t with a = s + i h, and the 2k x 4 real fit (4.10-4.13) is the
// realification of the complex least-squares fit min sum_k |a z_k + t - z'_k|^2 over the ring
// K = {i} ∪ N_i. Its solution is a = sum_k conj(c_k) z'_k / S with c_k = z_k - mean_K z and
// S = sum_k |c_k|^2 (t absorbs the means). So row i of the energy (4.6),
// T_i δ_i - L(v'_i) = a δ_i - (z'_i - mean_{N_i} z'), is complex-linear in z', and the
// 2n x 2n real system is an n x n Hermitian one: same minimiser, half the unknowns to order
// and about a quarter of the factorization work.
void add_vertex_row(uint32_t i, std::span<const uint32_t> ring, std::span<const Vec2> rest,
                    Triplets& m) {
  auto z = [&](uint32_t v) { return Complex(rest[v].x(), rest[v].y()); };
  Complex ring_mean = 0.0, k_mean = z(i);
  for (uint32_t j : ring) ring_mean += z(j), k_mean += z(j);
  ring_mean /= double(ring.size());
  k_mean /= double(ring.size() + 1);
  const Complex delta = z(i) - ring_mean;
  double spread = std::norm(z(i) - k_mean);
  for (uint32_t j : ring) spread += std::norm(z(j) - k_mean);
  const int row = int(i);
  // The similarity term; a ring collapsed to a point fits no similarity and adds none.
  if (spread > 0.0) {
    m.emplace_back(row, row, std::conj(z(i) - k_mean) * delta / spread);
    for (uint32_t j : ring) m.emplace_back(row, int(j), std::conj(z(j) - k_mean) * delta / spread);
  }
  // Minus the uniform Laplacian L(v'_i) = v'_i - mean of neighbours (4.4).
  m.emplace_back(row, row, -1.0);
  for (uint32_t j : ring) m.emplace_back(row, int(j), 1.0 / double(ring.size()));
}

// One hard-constrained solve: the free vertices minimise |M z|^2 with the anchors fixed. M is
// assembled straight into its free columns M_f; the anchored columns go to the right-hand
// side b = M_a z_a, and the normal equations M_f^H M_f z_f = -M_f^H b are solved.
StatusOr<std::vector<Vec2>> solve_once(std::span<const Vec2> rest, const Adjacency& nb,
                                       std::span<const uint32_t> anchors,
                                       std::span<const Vec2> goals) {
  const int n = int(rest.size());
  std::vector<int> free_index(size_t(n), -1);
  std::vector<Complex> fixed(size_t(n), 0.0);
  for (size_t k = 0; k < anchors.size(); ++k) {
    fixed[anchors[k]] = Complex(goals[k].x(), goals[k].y());
    free_index[anchors[k]] = -2;
  }
  int f = 0;
  for (int v = 0; v < n; ++v)
    if (free_index[size_t(v)] == -1) free_index[size_t(v)] = f++;
  std::vector<Vec2> out(rest.begin(), rest.end());
  for (size_t k = 0; k < anchors.size(); ++k) out[anchors[k]] = goals[k];
  if (f == 0) return out;
  Triplets trip;
  for (uint32_t i = 0; i < uint32_t(n); ++i)
    if (!nb.of(i).empty()) add_vertex_row(i, nb.of(i), rest, trip);
  Triplets free_trip;
  free_trip.reserve(trip.size());
  Eigen::VectorXcd b = Eigen::VectorXcd::Zero(n);
  for (const Eigen::Triplet<Complex>& t : trip) {
    const int c = free_index[size_t(t.col())];
    if (c >= 0) {
      free_trip.emplace_back(t.row(), c, t.value());
    } else {
      b(t.row()) += t.value() * fixed[size_t(t.col())];
    }
  }
  Eigen::SparseMatrix<Complex> mf(n, f);
  mf.setFromTriplets(free_trip.begin(), free_trip.end());
  const Eigen::SparseMatrix<Complex> normal = mf.adjoint() * mf;
  const Eigen::VectorXcd rhs = -(mf.adjoint() * b);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<Complex>> solver(normal);
  if (solver.info() != Eigen::Success) return internal_error("laplacian_align: singular system");
  const Eigen::VectorXcd x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite())
    return internal_error("laplacian_align: solve failed");
  for (int v = 0; v < n; ++v)
    if (free_index[size_t(v)] >= 0) {
      const Complex w = x(free_index[size_t(v)]);
      out[size_t(v)] = Vec2(w.real(), w.imag());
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
