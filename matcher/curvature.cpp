// Gaussian curvature by quadric fitting (thesis §3.3, eqs. 3.18-3.22; [GS03]). See
// curvature.h for the method and the unit convention.
#include "matcher/curvature.h"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mc::match {
namespace {

// The vertex, then its ring neighbours, ring by ring (breadth first), in a fixed order.
std::vector<uint32_t> gather_rings(const Adjacency& nb, uint32_t v, const CurvatureOptions& o) {
  std::vector<uint32_t> found{v};
  size_t ring_begin = 0;
  for (int ring = 1; ring <= o.max_rings; ++ring) {
    if (ring > o.rings && found.size() >= size_t(o.min_points)) break;
    const size_t ring_end = found.size();
    for (size_t i = ring_begin; i < ring_end; ++i)
      for (uint32_t w : nb.of(found[i]))
        if (std::find(found.begin(), found.end(), w) == found.end()) found.push_back(w);
    if (found.size() == ring_end) break;  // the component is exhausted
    ring_begin = ring_end;
  }
  return found;
}

// Frame of eq. 3.19; falls back to the y axis when n is (almost) the x axis.
void local_frame(const Vec3& n, Vec3& e1, Vec3& e2) {
  Vec3 t = Vec3::UnitX() - n * n.x();
  if (t.norm() < 1e-6) t = Vec3::UnitY() - n * n.y();
  e1 = t.normalized();
  e2 = n.cross(e1);
}

}  // namespace

CurvatureContext make_curvature_context(const Surface& s) {
  CurvatureContext c;
  c.surface = &s;
  c.neighbours = vertex_neighbours(s);
  c.normals = vertex_normals(s);
  return c;
}

std::optional<double> gaussian_curvature(const CurvatureContext& ctx, uint32_t v,
                                         const CurvatureOptions& options) {
  const Surface& s = *ctx.surface;
  if (v >= s.vertex_count() || ctx.normals[v].squaredNorm() == 0.0) return std::nullopt;
  const std::vector<uint32_t> pts = gather_rings(ctx.neighbours, v, options);
  if (pts.size() < size_t(std::max(6, options.min_points))) return std::nullopt;
  Vec3 e1, e2;
  const Vec3& n = ctx.normals[v];
  local_frame(n, e1, e2);
  // Fit in coordinates scaled by the neighbourhood radius rho for conditioning; K scales by
  // 1 / rho² back to mesh units.
  double rho = 0.0;
  for (uint32_t w : pts) rho = std::max(rho, (s.positions[w] - s.positions[v]).norm());
  if (!(rho > 0.0)) return std::nullopt;
  Eigen::MatrixXd A(pts.size(), 6);
  Eigen::VectorXd b(pts.size());
  for (size_t j = 0; j < pts.size(); ++j) {
    const Vec3 d = (s.positions[pts[j]] - s.positions[v]) / rho;
    const double x = e1.dot(d), y = e2.dot(d);
    A.row(long(j)) << x * x, x * y, y * y, x, y, 1.0;
    b(long(j)) = n.dot(d);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-8);
  if (qr.rank() < 6) return std::nullopt;
  const Eigen::VectorXd q = qr.solve(b);  // a b c d e f of eq. 3.21
  const double slope = 1.0 + q(3) * q(3) + q(4) * q(4);
  const double k_scaled = (4.0 * q(0) * q(2) - q(1) * q(1)) / (slope * slope);  // eq. 3.22
  const double ratio = options.length_unit / rho;
  const double k = k_scaled * ratio * ratio;
  if (!std::isfinite(k)) return std::nullopt;
  return k;
}

std::optional<double> gaussian_curvature_at(const CurvatureContext& ctx, const SurfacePoint& p,
                                            const CurvatureOptions& options,
                                            std::vector<double>& cache) {
  const Surface& s = *ctx.surface;
  if (p.triangle >= s.triangle_count()) return std::nullopt;
  if (cache.size() != s.vertex_count())
    cache.assign(s.vertex_count(), std::numeric_limits<double>::quiet_NaN());
  const double w[3] = {1.0 - p.u - p.v, p.u, p.v};
  double sum = 0.0, weight = 0.0;
  for (int k = 0; k < 3; ++k) {
    const uint32_t v = s.triangles[p.triangle][size_t(k)];
    if (std::isnan(cache[v])) {
      const std::optional<double> kv = gaussian_curvature(ctx, v, options);
      cache[v] = kv ? *kv : std::numeric_limits<double>::infinity();  // inf: no value
    }
    if (std::isinf(cache[v])) continue;
    sum += w[k] * cache[v];
    weight += w[k];
  }
  if (weight <= 1e-12) {
    // The point sits on corners without a value; fall back to any corner that has one.
    for (int k = 0; k < 3; ++k) {
      const double kv = cache[s.triangles[p.triangle][size_t(k)]];
      if (!std::isinf(kv)) return kv;
    }
    return std::nullopt;
  }
  return sum / weight;
}

}  // namespace mc::match
