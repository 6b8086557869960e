#include "matcher/nonrigid_fit.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <cmath>

namespace mc::match {
namespace {

double mean_edge_length(const Surface& s, const Adjacency& nb) {
  double sum = 0.0;
  size_t count = 0;
  for (uint32_t i = 0; i < s.vertex_count(); ++i)
    for (uint32_t j : nb.of(i))
      if (j > i) sum += (s.positions[i] - s.positions[j]).norm(), ++count;
  return count ? sum / double(count) : 0.0;
}

}  // namespace

std::vector<Vec3> nonrigid_fit(const Surface& surface, std::span<const Vec3> start,
                               const Surface& target, const ClosestPointFinder& finder,
                               const NonrigidOptions& options) {
  const size_t n = surface.vertex_count();
  Surface current = surface;
  current.positions.assign(start.begin(), start.end());
  if (n == 0 || start.size() != n || surface.triangle_count() == 0) return current.positions;
  const Adjacency nb = vertex_neighbours(surface);
  const double max_distance = options.max_distance_edges * mean_edge_length(surface, nb);
  const double min_cos = std::cos(options.max_normal_angle_deg * M_PI / 180.0);
  using Sparse = Eigen::SparseMatrix<double>;
  // The membrane on the displacements, the same in every step but for the stiffness.
  std::vector<Eigen::Triplet<double>> membrane;
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t j : nb.of(i)) {
      if (j <= i) continue;
      for (int a = 0; a < 3; ++a) {
        const int ri = int(3 * i) + a, rj = int(3 * j) + a;
        membrane.emplace_back(ri, ri, 1.0);
        membrane.emplace_back(rj, rj, 1.0);
        membrane.emplace_back(ri, rj, -1.0);
        membrane.emplace_back(rj, ri, -1.0);
      }
    }
  Sparse laplacian(Eigen::Index(3 * n), Eigen::Index(3 * n));
  laplacian.setFromTriplets(membrane.begin(), membrane.end());
  Eigen::SimplicialLDLT<Sparse> solver;
  bool analyzed = false;
  for (const double stiffness : options.stiffness) {
    const std::vector<Vec3> normals = vertex_normals(current);
    std::vector<Eigen::Triplet<double>> data;
    data.reserve(9 * n + 3 * n);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(Eigen::Index(3 * n));
    for (uint32_t i = 0; i < n; ++i) {
      for (int a = 0; a < 3; ++a) data.emplace_back(int(3 * i) + a, int(3 * i) + a, options.anchor);
      // Every vertex writes its whole 3x3 block (zero when unpaired), so that the pattern
      // stays the one analyzed in the first step.
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      const auto hit = finder.closest(current.positions[i]);
      const Vec3 cross = target.triangle_cross(hit.triangle);
      const double len = cross.norm();
      if (hit.distance <= max_distance && len > 0.0 && cross.dot(normals[i]) >= min_cos * len) {
        const Vec3 nt = cross / len;
        m = nt * nt.transpose() + options.point_weight * Eigen::Matrix3d::Identity();
        rhs.segment<3>(Eigen::Index(3 * i)) = m * (hit.point - current.positions[i]);
      }
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) data.emplace_back(int(3 * i) + r, int(3 * i) + c, m(r, c));
    }
    Sparse a(Eigen::Index(3 * n), Eigen::Index(3 * n));
    a.setFromTriplets(data.begin(), data.end());
    a += stiffness * laplacian;
    if (!analyzed) solver.analyzePattern(a), analyzed = true;
    solver.factorize(a);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd u = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !u.allFinite()) break;
    for (uint32_t i = 0; i < n; ++i) current.positions[i] += u.segment<3>(Eigen::Index(3 * i));
  }
  return current.positions;
}

}  // namespace mc::match
