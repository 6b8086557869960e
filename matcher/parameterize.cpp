// Parametrization of disk patches (thesis §4.2): own Tutte / Floater mean-value mapping with
// an Eigen sparse solve, and CGAL Surface_mesh_parameterization behind the same interface.
// Papers: W. T. Tutte, "How to draw a graph" (1963); M. S. Floater, "Mean value coordinates"
// (CAGD 2003); Desbrun, Meyer, Alliez (2002); Eck et al. (1995); Lévy et al., "Least squares
// conformal maps" (2002); Liu et al., "A local/global approach to mesh parameterization"
// (2008). CGAL types stay inside this file.
#ifndef CGAL_EIGEN3_ENABLED
#define CGAL_EIGEN3_ENABLED 1  // CGAL's parameterizers need Eigen_solver_traits
#endif
#include "matcher/parameterize.h"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/ARAP_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Circular_border_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_authalic_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Discrete_conformal_map_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/Mean_value_coordinates_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <string>
#include <unordered_map>

namespace mc::match {

std::string_view param_method_name(ParamMethod m) {
  switch (m) {
    case ParamMethod::kTutte: return "tutte";
    case ParamMethod::kMeanValue: return "mean_value";
    case ParamMethod::kSymmetricMeanValue: return "symmetric_mean_value";
    case ParamMethod::kCgalDiscreteAuthalic: return "cgal_discrete_authalic";
    case ParamMethod::kCgalDiscreteConformal: return "cgal_discrete_conformal";
    case ParamMethod::kCgalMeanValue: return "cgal_mean_value";
    case ParamMethod::kCgalLscm: return "cgal_lscm";
    case ParamMethod::kCgalArap: return "cgal_arap";
  }
  return "unknown";
}

namespace {

uint64_t edge_key(uint32_t a, uint32_t b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(a) << 32) | b;
}

// Number of triangles on each undirected edge.
std::unordered_map<uint64_t, uint32_t> edge_counts(std::span<const Tri> tris) {
  std::unordered_map<uint64_t, uint32_t> count;
  count.reserve(tris.size() * 2);
  for (const Tri& t : tris)
    for (int k = 0; k < 3; ++k) ++count[edge_key(t[size_t(k)], t[size_t((k + 1) % 3)])];
  return count;
}

// One connected component (through shared vertices) covering every vertex.
bool single_component_covering(const Surface& s) {
  const Adjacency nb = vertex_neighbours(s);
  std::vector<char> seen(s.vertex_count(), 0);
  std::vector<uint32_t> stack = {0};
  seen[0] = 1;
  size_t reached = 1;
  while (!stack.empty()) {
    const uint32_t v = stack.back();
    stack.pop_back();
    for (uint32_t w : nb.of(v))
      if (!seen[w]) seen[w] = 1, ++reached, stack.push_back(w);
  }
  return reached == s.vertex_count();
}

Status check_disk(const Surface& s, size_t boundary_edges, size_t edges) {
  if (s.vertex_count() < 3 || s.triangle_count() < 1) return bad_input("patch is empty");
  for (const Tri& t : s.triangles)
    for (uint32_t v : t)
      if (v >= s.vertex_count()) return bad_input("triangle index out of range");
  if (!single_component_covering(s))
    return bad_input("patch is not one component covering every vertex");
  const int64_t chi = int64_t(s.vertex_count()) - int64_t(edges) + int64_t(s.triangle_count());
  if (chi != 1) return bad_input("patch is not a disk: Euler characteristic " + std::to_string(chi));
  (void)boundary_edges;
  return Status::ok_status();
}

// Boundary vertices placed on a circle of circumference equal to the boundary length, by
// arc length (chord lengths in 3D).
std::vector<Vec2> circle_border(const Surface& s, std::span<const uint32_t> loop) {
  const size_t n = loop.size();
  std::vector<double> acc(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i)
    acc[i + 1] = acc[i] + (s.positions[loop[(i + 1) % n]] - s.positions[loop[i]]).norm();
  const double total = acc[n] > 0.0 ? acc[n] : 1.0;
  const double radius = total / (2.0 * M_PI);
  std::vector<Vec2> out(n);
  for (size_t i = 0; i < n; ++i) {
    const double phi = 2.0 * M_PI * acc[i] / total;
    out[i] = radius * Vec2(std::cos(phi), std::sin(phi));
  }
  return out;
}

// tan(θ/2) of the angle at `a` between a->b and a->c, stable for small and obtuse angles.
double half_angle_tan(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const double denom = e1.norm() * e2.norm() + e1.dot(e2);
  const double cross = e1.cross(e2).norm();
  return denom > 0.0 ? cross / denom : 1e12;
}

enum class Weights { kUniform, kMeanValue, kSymmetricMeanValue };

// Own fixed-border barycentric mapping: boundary on a circle, uniform (Tutte), mean-value
// (Floater) or symmetric mean-value weights.
StatusOr<std::vector<Vec2>> barycentric_map(const Surface& s, std::span<const uint32_t> loop,
                                            Weights kind) {
  std::vector<Vec2> uv(s.vertex_count(), Vec2::Zero());
  std::vector<uint8_t> on_border(s.vertex_count(), 0);
  const std::vector<Vec2> border = circle_border(s, loop);
  for (size_t i = 0; i < loop.size(); ++i) uv[loop[i]] = border[i], on_border[loop[i]] = 1;
  const CornerWeights weights = [&](uint32_t i, uint32_t j, uint32_t l) -> std::array<double, 2> {
    if (kind == Weights::kUniform) return {0.5, 0.5};  // each interior edge is seen twice
    const Vec3 &pi = s.positions[i], &pj = s.positions[j], &pl = s.positions[l];
    const double tan_i = half_angle_tan(pi, pj, pl);
    const double len_ij = std::max((pj - pi).norm(), 1e-300);
    const double len_il = std::max((pl - pi).norm(), 1e-300);
    if (kind == Weights::kMeanValue) return {tan_i / len_ij, tan_i / len_il};
    // Symmetric: edge (i, j) of this triangle gets half of the half-angle tangents at both of
    // its ends, the same value the corner at j adds to (j, i).
    const double tan_j = half_angle_tan(pj, pl, pi), tan_l = half_angle_tan(pl, pi, pj);
    return {0.5 * (tan_i + tan_j) / len_ij, 0.5 * (tan_i + tan_l) / len_il};
  };
  return barycentric_embedding(std::move(uv), on_border, s.triangles, weights, "parametrization",
                               kind != Weights::kMeanValue);
}

// The barycentric system: positive weights make it an irreducibly diagonally dominant
// M-matrix, symmetric ones a positive definite one.
StatusOr<Eigen::MatrixXd> solve_weights_system(const Eigen::SparseMatrix<double>& a,
                                               const Eigen::MatrixXd& rhs, bool symmetric,
                                               std::string_view context) {
  Eigen::MatrixXd x;
  if (symmetric) {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(a);
    if (solver.info() != Eigen::Success)
      return internal_error(std::string(context) + ": singular system");
    x = solver.solve(rhs);
  } else {
    Eigen::SparseLU<Eigen::SparseMatrix<double>> solver;
    solver.compute(a);
    if (solver.info() != Eigen::Success)
      return internal_error(std::string(context) + ": singular system");
    x = solver.solve(rhs);
  }
  if (!x.allFinite()) return internal_error(std::string(context) + ": solve failed");
  return x;
}

}  // namespace

StatusOr<std::vector<Vec2>> barycentric_embedding(std::vector<Vec2> uv,
                                                  std::span<const uint8_t> fixed,
                                                  std::span<const Tri> triangles,
                                                  const CornerWeights& corner_weights,
                                                  std::string_view context,
                                                  bool symmetric_weights) {
  const size_t n = uv.size();
  std::vector<int32_t> index(n, -1);  // free-vertex index, -1 for fixed vertices
  int32_t m = 0;
  for (size_t v = 0; v < n; ++v)
    if (!fixed[v]) index[v] = m++;
  if (m == 0) return uv;
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(triangles.size() * 12);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, 2);
  std::vector<double> diag(size_t(m), 0.0);
  auto add = [&](uint32_t i, uint32_t j, double w) {
    if (index[i] < 0) return;
    diag[size_t(index[i])] += w;
    if (index[j] >= 0) {
      trip.emplace_back(index[i], index[j], -w);
    } else {
      rhs.row(index[i]) += w * uv[j].transpose();
    }
  };
  for (const Tri& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t i = t[size_t(k)], j = t[size_t((k + 1) % 3)], l = t[size_t((k + 2) % 3)];
      const std::array<double, 2> w = corner_weights(i, j, l);
      add(i, j, w[0]);
      add(i, l, w[1]);
    }
  for (int32_t i = 0; i < m; ++i) trip.emplace_back(i, i, diag[size_t(i)]);
  Eigen::SparseMatrix<double> a(m, m);
  a.setFromTriplets(trip.begin(), trip.end());
  MC_ASSIGN_OR_RETURN(const Eigen::MatrixXd x,
                      solve_weights_system(a, rhs, symmetric_weights, context));
  for (size_t v = 0; v < n; ++v)
    if (index[v] >= 0) uv[v] = x.row(index[v]).transpose();
  return uv;
}

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace smp = CGAL::Surface_mesh_parameterization;

template <typename Parameterizer>
StatusOr<std::vector<Vec2>> cgal_map(const Surface& s, std::span<const uint32_t> loop,
                                     Parameterizer parameterizer) {
  CgalMesh mesh;
  std::vector<CgalMesh::Vertex_index> vid;
  vid.reserve(s.vertex_count());
  for (const Vec3& p : s.positions) vid.push_back(mesh.add_vertex({p.x(), p.y(), p.z()}));
  for (const Tri& t : s.triangles)
    if (mesh.add_face(vid[t[0]], vid[t[1]], vid[t[2]]) == CgalMesh::null_face())
      return bad_input("parametrization: CGAL rejected a face (non-manifold patch)");
  // The border halfedge whose target is loop[0] and source loop.back(): CGAL wants a
  // halfedge on the border (face null).
  const auto h = mesh.halfedge(vid[loop.back()], vid[loop.front()]);
  auto border = mesh.opposite(h);
  if (h == CgalMesh::null_halfedge() || !mesh.is_border(border))
    return internal_error("parametrization: boundary halfedge not found");
  auto uv_map = mesh.add_property_map<CgalMesh::Vertex_index, Kernel::Point_2>("v:uv").first;
  const smp::Error_code code = smp::parameterize(mesh, parameterizer, border, uv_map);
  if (code != smp::OK)
    return internal_error(std::string("parametrization: CGAL: ") + smp::get_error_message(code));
  std::vector<Vec2> uv(s.vertex_count());
  for (size_t v = 0; v < s.vertex_count(); ++v) {
    const auto& q = uv_map[vid[v]];
    uv[v] = Vec2(q.x(), q.y());
  }
  return uv;
}

StatusOr<std::vector<Vec2>> run_method(const Surface& s, std::span<const uint32_t> loop,
                                       ParamMethod method) {
  using Border = smp::Circular_border_arc_length_parameterizer_3<CgalMesh>;
  switch (method) {
    case ParamMethod::kTutte: return barycentric_map(s, loop, Weights::kUniform);
    case ParamMethod::kMeanValue: return barycentric_map(s, loop, Weights::kMeanValue);
    case ParamMethod::kSymmetricMeanValue:
      return barycentric_map(s, loop, Weights::kSymmetricMeanValue);
    case ParamMethod::kCgalDiscreteAuthalic:
      return cgal_map(s, loop, smp::Discrete_authalic_parameterizer_3<CgalMesh, Border>());
    case ParamMethod::kCgalDiscreteConformal:
      return cgal_map(s, loop, smp::Discrete_conformal_map_parameterizer_3<CgalMesh, Border>());
    case ParamMethod::kCgalMeanValue:
      return cgal_map(s, loop, smp::Mean_value_coordinates_parameterizer_3<CgalMesh, Border>());
    case ParamMethod::kCgalLscm: return cgal_map(s, loop, smp::LSCM_parameterizer_3<CgalMesh>());
    case ParamMethod::kCgalArap: return cgal_map(s, loop, smp::ARAP_parameterizer_3<CgalMesh>());
  }
  return invalid_argument("parametrization: unknown method");
}

// Counter-clockwise, centred, scaled to the 3D area.
void normalise(const Surface& s, std::vector<Vec2>& uv) {
  double area = 0.0;
  for (const Tri& t : s.triangles) area += signed_area(uv[t[0]], uv[t[1]], uv[t[2]]);
  if (area < 0.0)
    for (Vec2& p : uv) p.y() = -p.y();
  Vec2 centre = Vec2::Zero();
  for (const Vec2& p : uv) centre += p;
  centre /= double(uv.size());
  const double target = s.area();
  const double scale = std::abs(area) > 0.0 ? std::sqrt(target / std::abs(area)) : 1.0;
  for (Vec2& p : uv) p = (p - centre) * scale;
}

// Closed-segment intersection test (touching counts).
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = signed_area(c, d, a), d2 = signed_area(c, d, b);
  const double d3 = signed_area(a, b, c), d4 = signed_area(a, b, d);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
    return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r, double o) {
    return o == 0.0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4);
}

}  // namespace

StatusOr<std::vector<uint32_t>> boundary_loop(const Surface& disk) {
  const auto count = edge_counts(disk.triangles);
  std::unordered_map<uint32_t, uint32_t> next;
  for (const Tri& t : disk.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      const uint32_t c = count.at(edge_key(a, b));
      if (c > 2) return bad_input("non-manifold edge in patch");
      if (c == 2) continue;
      if (!next.emplace(a, b).second) return bad_input("boundary passes a vertex twice");
    }
  if (next.empty()) return bad_input("patch has no boundary");
  std::vector<uint32_t> loop;
  uint32_t v = next.begin()->first;
  const uint32_t start = v;
  do {
    loop.push_back(v);
    const auto it = next.find(v);
    if (it == next.end()) return bad_input("boundary is not closed (inconsistent orientation)");
    v = it->second;
  } while (v != start && loop.size() <= next.size());
  if (v != start || loop.size() != next.size())
    return bad_input("patch has " + std::string(loop.size() < next.size() ? "several" : "broken") +
                     " boundary loops");
  return loop;
}

namespace {

StatusOr<Parametrization> parameterize_with(const Surface& disk, std::vector<uint32_t> loop,
                                            ParamMethod method) {
  MC_ASSIGN_OR_RETURN(std::vector<Vec2> uv, run_method(disk, loop, method));
  for (const Vec2& p : uv)
    if (!p.allFinite()) return internal_error("parametrization: non-finite coordinates");
  normalise(disk, uv);
  const InjectivityReport rep = check_injective(uv, disk.triangles, loop);
  if (!rep.injective())
    return bad_input("parametrization (" + std::string(param_method_name(method)) +
                     ") not injective: " + std::to_string(rep.flipped) + " flipped triangles, " +
                     std::to_string(rep.boundary_crossings) + " boundary crossings");
  return Parametrization{std::move(uv), std::move(loop), method};
}

}  // namespace

StatusOr<Parametrization> parameterize(const Surface& disk, const ParamOptions& options) {
  try {
    MC_ASSIGN_OR_RETURN(std::vector<uint32_t> loop, boundary_loop(disk));
    MC_RETURN_IF_ERROR(check_disk(disk, loop.size(), edge_counts(disk.triangles).size()));
    auto first = parameterize_with(disk, loop, options.method);
    if (first.ok() || options.fallback == options.method) return first;
    auto second = parameterize_with(disk, std::move(loop), options.fallback);
    if (second.ok()) return second;
    return first.status();
  } catch (const std::exception& e) {
    return internal_error(std::string("parametrization: ") + e.what());
  }
}

InjectivityReport check_injective(std::span<const Vec2> uv, std::span<const Tri> triangles,
                                  std::span<const uint32_t> boundary, double area_epsilon) {
  InjectivityReport rep;
  for (const Tri& t : triangles)
    if (!(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]) > area_epsilon)) ++rep.flipped;
  const size_t n = boundary.size();
  // Sort edges by min x so that each edge is only tested against edges it can overlap.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  auto lo = [&](size_t e) { return std::min(uv[boundary[e]].x(), uv[boundary[(e + 1) % n]].x()); };
  auto hi = [&](size_t e) { return std::max(uv[boundary[e]].x(), uv[boundary[(e + 1) % n]].x()); };
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return lo(a) < lo(b); });
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n && lo(order[j]) <= hi(order[i]); ++j) {
      const size_t e = order[i], f = order[j];
      if ((e + 1) % n == f || (f + 1) % n == e) continue;  // adjacent edges share a vertex
      if (segments_intersect(uv[boundary[e]], uv[boundary[(e + 1) % n]], uv[boundary[f]],
                             uv[boundary[(f + 1) % n]]))
        ++rep.boundary_crossings;
    }
  return rep;
}

Distortion param_distortion(const Surface& disk, std::span<const Vec2> uv) {
  double uv_area = 0.0;
  for (const Tri& t : disk.triangles) uv_area += std::abs(signed_area(uv[t[0]], uv[t[1]], uv[t[2]]));
  const double area3 = disk.area();
  const double scale = uv_area > 0.0 ? std::sqrt(area3 / uv_area) : 1.0;
  Distortion d;
  double wsum = 0.0;
  for (uint32_t t = 0; t < disk.triangle_count(); ++t) {
    const Vec3 e1 = disk.corner(t, 1) - disk.corner(t, 0), e2 = disk.corner(t, 2) - disk.corner(t, 0);
    const double a = disk.triangle_area(t);
    if (!(a > 0.0) || e1.norm() == 0.0) continue;
    const Vec3 x = e1.normalized(), y = e1.cross(e2).cross(e1).normalized();
    Eigen::Matrix2d p, u;
    p << e1.dot(x), e2.dot(x), e1.dot(y), e2.dot(y);
    const Tri& tri = disk.triangles[t];
    u.col(0) = scale * (uv[tri[1]] - uv[tri[0]]);
    u.col(1) = scale * (uv[tri[2]] - uv[tri[0]]);
    const Eigen::Vector2d sv = Eigen::JacobiSVD<Eigen::Matrix2d>(u * p.inverse()).singularValues();
    const double s1 = sv(0), s2 = std::max(sv(1), 1e-12);
    d.angle += a * 0.5 * (s1 / s2 + s2 / s1);
    d.area += a * 0.5 * (s1 * s2 + 1.0 / std::max(s1 * s2, 1e-24));
    wsum += a;
  }
  if (wsum > 0.0) d.angle /= wsum, d.area /= wsum;
  return d;
}

}  // namespace mc::match
