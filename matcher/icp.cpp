// Point-to-plane ICP of a source patch against a target patch surface: thesis §4.1,
// Algorithm 3, eq. 4.2 (Chen & Medioni 1992; rejection rules after Rusinkiewicz & Levoy
// 2001 and Turk & Levoy 1994; closest point on a triangle after Ericson 2005, §5.1.5;
// k-d tree: nanoflann). See icp.h for the contract.
#include "matcher/icp.h"


#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "matcher/manifold.h"
#include "matcher/point_kd_tree.h"

namespace mc::match {
namespace {

// The target side: k-d tree, incidence, unit normals and open-boundary features.
class Target {
 public:
  // `smooth`: also the vertex normals (the symmetric objective's smooth_normal()).
  Target(const Surface& s, bool smooth)
      : s_(s), cloud_{&s.positions}, tree_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    vt_ = vertex_triangles(s);
    if (smooth) vertex_normals_ = vertex_normals(s);
    normals_.resize(s.triangle_count());
    spheres_.resize(s.triangle_count());
    for (uint32_t t = 0; t < s.triangle_count(); ++t) {
      const Vec3 c = s.triangle_cross(t);
      normals_[t] = c.squaredNorm() > 0 ? Vec3(c.normalized()) : Vec3::Zero();
      const Vec3 centre = (s.corner(t, 0) + s.corner(t, 1) + s.corner(t, 2)) / 3.0;
      double radius = 0;
      for (int k = 0; k < 3; ++k) radius = std::max(radius, (s.corner(t, k) - centre).norm());
      spheres_[t] = {centre, radius};
    }
    visited_.assign(s.triangle_count(), 0);
    const ManifoldFlags f = manifold_flags(s.triangles, s.vertex_count());
    boundary_vertex_ = f.vertex_on_boundary;
    mark_boundary_edges();
  }

  struct Hit {
    Vec3 point;
    TriangleProjection at;  // barycentrics of `point` in `triangle`
    uint32_t triangle = 0;
    double distance = INFINITY;
    bool on_boundary = false;
  };

  Hit closest(const Vec3& p, int k) const {
    uint32_t idx[32];
    double d2[32];
    const size_t n = tree_.knnSearch(p.data(), size_t(std::clamp(k, 1, 32)), idx, d2);
    Hit best;
    if (++epoch_ == 0) std::fill(visited_.begin(), visited_.end(), 0), epoch_ = 1;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t t : vt_.of(idx[i])) {
        if (visited_[t] == epoch_) continue;
        visited_[t] = epoch_;
        consider(p, t, best);
      }
    return best;
  }
  const Vec3& normal(uint32_t t) const { return normals_[t]; }
  const Surface& surface() const { return s_; }
  // The target's vertex normals interpolated at a hit (unit; the face normal where they
  // cancel).
  Vec3 smooth_normal(const Hit& h) const {
    const Tri& t = s_.triangles[h.triangle];
    const Vec3 n = (1.0 - h.at.u - h.at.v) * vertex_normals_[t[0]] +
                   h.at.u * vertex_normals_[t[1]] + h.at.v * vertex_normals_[t[2]];
    return n.squaredNorm() > 1e-12 ? Vec3(n.normalized()) : normals_[h.triangle];
  }

 private:
  void consider(const Vec3& p, uint32_t t, Hit& best) const {
    if (normals_[t].squaredNorm() == 0) return;  // zero-area triangle: no plane to fit
    // No point of the triangle is nearer than its bounding sphere.
    const Sphere& sphere = spheres_[t];
    if ((p - sphere.centre).norm() - sphere.radius >= best.distance) return;
    const Vec3 a = s_.corner(t, 0), b = s_.corner(t, 1), c = s_.corner(t, 2);
    const TriangleProjection proj = project_on_triangle(p, a, b, c);
    const int feature = proj.feature;
    const Vec3 q = proj.point(a, b, c);
    const double d = (q - p).norm();
    if (d >= best.distance) return;
    best = {q, proj, t, d, on_boundary(t, feature)};
  }
  bool on_boundary(uint32_t t, int feature) const {
    if (feature < 3) return boundary_vertex_[s_.triangles[t][feature]] != 0;
    if (feature < 6) return (boundary_edges_[t] >> (feature - 3)) & 1u;
    return false;
  }
  // An edge (a, b) of t is on the boundary when no other triangle around a has b.
  void mark_boundary_edges() {
    boundary_edges_.assign(s_.triangle_count(), 0);
    for (uint32_t t = 0; t < s_.triangle_count(); ++t)
      for (int e = 0; e < 3; ++e) {
        const uint32_t a = s_.triangles[t][e], b = s_.triangles[t][(e + 1) % 3];
        if (!boundary_vertex_[a] || !boundary_vertex_[b]) continue;
        bool shared = false;
        for (uint32_t u : vt_.of(a)) {
          const Tri& tu = s_.triangles[u];
          shared |= u != t && (tu[0] == b || tu[1] == b || tu[2] == b);
        }
        if (!shared) boundary_edges_[t] |= uint8_t(1u << e);
      }
  }

  const Surface& s_;
  PointCloud cloud_;
  PointKdTree tree_;
  Adjacency vt_;
  std::vector<Vec3> normals_;
  std::vector<Vec3> vertex_normals_;
  std::vector<uint8_t> boundary_vertex_;
  std::vector<uint8_t> boundary_edges_;
  struct Sphere {
    Vec3 centre;
    double radius;
  };
  std::vector<Sphere> spheres_;  // per triangle: centroid and the farthest corner's distance
  // Triangles already considered in the current query (epoch stamps; one query at a time).
  mutable std::vector<uint32_t> visited_;
  mutable uint32_t epoch_ = 0;
};

struct Pair {
  Vec3 p;  // transformed source point
  Vec3 q;  // closest target point
  Vec3 n;  // the residual's normal: the target triangle's, or the symmetric normal sum
  double distance;
};

// Pairs every transformed source vertex with the target and applies the rejection rules.
std::vector<Pair> pair_points(const std::vector<Vec3>& moved, const std::vector<Vec3>& normals,
                              const Eigen::Matrix3d& rotation, const Target& target,
                              const IcpOptions& opt, double floor) {
  std::vector<Pair> pairs;
  pairs.reserve(moved.size());
  const double cos_max = std::cos(opt.max_normal_angle_deg * M_PI / 180.0);
  for (size_t i = 0; i < moved.size(); ++i) {
    const Target::Hit h = target.closest(moved[i], opt.nearest_vertices);
    if (!std::isfinite(h.distance)) continue;
    if (opt.reject_target_boundary && h.on_boundary) continue;
    const Vec3& n = target.normal(h.triangle);
    const Vec3 ns = rotation * normals[i];
    if (normals[i].squaredNorm() > 0 && ns.dot(n) < cos_max) continue;
    if (opt.objective != IcpObjective::kPointToPlane) {
      const Vec3 sum = ns + target.smooth_normal(h);
      pairs.push_back({moved[i], h.point, sum.squaredNorm() > 1e-12 ? Vec3(sum.normalized()) : n,
                       h.distance});
    } else {
      pairs.push_back({moved[i], h.point, n, h.distance});
    }
  }
  if (pairs.empty()) return pairs;
  std::vector<double> d(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) d[i] = pairs[i].distance;
  std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
  const double limit = std::max(opt.outlier_factor * d[d.size() / 2], floor);
  std::erase_if(pairs, [&](const Pair& x) { return x.distance > limit; });
  return pairs;
}

double diagonal(const std::vector<Vec3>& p) {
  Eigen::AlignedBox3d box;
  for (const Vec3& x : p) box.extend(x);
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

Eigen::Matrix3d skew(const Vec3& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Normal equations of the linearised objective plus the soft constraint, about the centre
// `c` (conditioning; the symmetric step rotates about it). Unknowns x = [omega, t]: for
// point-to-plane omega is the small rotation; for the symmetric objective it is the half
// rotation a of Rusinkiewicz 2019 (eq. 8: residual (p - q).n + ((p + q) x n).a + n.t).
void accumulate(const std::vector<Pair>& pairs, const IcpConstraint* c,
                const RigidTransform& current, const IcpOptions& opt, const Vec3& centre,
                Mat6& A, Vec6& b) {
  const IcpObjective objective = opt.objective;
  A.setZero();
  b.setZero();
  const bool symmetric = objective != IcpObjective::kPointToPlane;
  for (const Pair& x : pairs) {
    const Vec3 p = x.p - centre, q = x.q - centre;
    Vec6 j;
    j << (symmetric ? Vec3(p + q) : p).cross(x.n), x.n;
    const double r = (p - q).dot(x.n);
    A += j * j.transpose();
    b += j * r;
  }
  // The symmetric unknown a rotates by twice its angle: d(R p)/da = 2 (a x p).
  const double lever = symmetric ? 2.0 : 1.0;
  if (opt.point_weight > 0.0) {
    // Sum over the pairs of w |p + omega x p + t - q|^2: closed-form normal equations.
    Eigen::Matrix3d pp = Eigen::Matrix3d::Zero();
    Vec3 sp = Vec3::Zero(), se = Vec3::Zero(), pe = Vec3::Zero();
    for (const Pair& x : pairs) {
      const Vec3 p = x.p - centre, e = x.p - x.q;
      const Eigen::Matrix3d px = lever * skew(p);  // omega x p = -[p]x omega
      pp += px.transpose() * px;
      sp += lever * p;
      se += e;
      pe += px.transpose() * e;
    }
    const double w = opt.point_weight;
    // Rows: J = [-px, I]; A += w J^T J, b += w J^T e.
    A.topLeftCorner<3, 3>() += w * pp;
    A.topRightCorner<3, 3>() += -w * skew(sp).transpose();
    A.bottomLeftCorner<3, 3>() += -w * skew(sp);
    A.bottomRightCorner<3, 3>() += w * double(pairs.size()) * Eigen::Matrix3d::Identity();
    b.head<3>() += -w * pe;
    b.tail<3>() += w * se;
  }
  if (c == nullptr || c->weight <= 0.0) return;
  for (size_t i = 0; i < c->source_points.size(); ++i) {
    const Vec3 p = current.apply(c->source_points[i]) - centre;
    const Vec3 e = p - (c->target_points[i] - centre);
    for (int k = 0; k < 3; ++k) {
      Vec6 j;
      j << lever * p.cross(Vec3::Unit(k)), Vec3::Unit(k);  // d/d omega of (omega x p)_k
      A += c->weight * j * j.transpose();
      b += c->weight * j * e[k];
    }
  }
}

RigidTransform solve_step(const Mat6& A, const Vec6& b, IcpObjective objective,
                          const Vec3& centre) {
  const double damping = 1e-9 * std::max(A.trace(), 1e-300);
  const Vec6 x = -(A + damping * Mat6::Identity()).ldlt().solve(b);
  const Vec3 w = x.head<3>();
  const double norm = w.norm();
  // Point-to-plane: the rotation exp(omega) then the translation. Symmetric (Rusinkiewicz
  // 2019, eq. 9): R_h T(t) R_h with R_h the rotation by atan(|a|) about a.
  Eigen::Matrix3d half = Eigen::Matrix3d::Identity();
  const bool symmetric = objective != IcpObjective::kPointToPlane;
  const double angle = symmetric ? std::atan(norm) : norm;
  if (norm > 0) half = Eigen::AngleAxisd(angle, w / norm).toRotationMatrix();
  RigidTransform step;
  step.rotation = symmetric ? Eigen::Matrix3d(half * half) : half;
  const Vec3 t = symmetric ? Vec3(half * x.tail<3>()) : Vec3(x.tail<3>());
  // About the centre: p -> R (p - c) + c + t.
  step.translation = centre - step.rotation * centre + t;
  return step;
}

bool all_finite(const std::vector<Vec3>& v) {
  return std::all_of(v.begin(), v.end(), [](const Vec3& p) { return p.allFinite(); });
}

Status check_target(const Surface& target) {
  if (target.triangle_count() == 0) return invalid_argument("icp: empty source or target patch");
  for (const Tri& t : target.triangles)
    for (uint32_t v : t)
      if (v >= target.vertex_count()) return invalid_argument("icp: bad target triangle");
  if (!all_finite(target.positions)) return invalid_argument("icp: non-finite position");
  return Status::ok_status();
}

Status check_source(const Surface& source, const IcpConstraint* c) {
  if (source.vertex_count() == 0) return invalid_argument("icp: empty source or target patch");
  if (c != nullptr && c->source_points.size() != c->target_points.size())
    return invalid_argument("icp: constraint point counts differ");
  if (!all_finite(source.positions) ||
      (c != nullptr && (!all_finite(c->source_points) || !all_finite(c->target_points))))
    return invalid_argument("icp: non-finite position");
  return Status::ok_status();
}

Status check_inputs(const Surface& source, const Surface& target, const IcpConstraint* c) {
  if (source.vertex_count() == 0 || target.triangle_count() == 0)
    return invalid_argument("icp: empty source or target patch");
  MC_RETURN_IF_ERROR(check_target(target));
  return check_source(source, c);
}

// The source side: vertex positions and normals, optionally every `stride`-th vertex only
// (the coarse candidate pass samples the source, after Rusinkiewicz & Levoy 2001).
struct Source {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;
  double floor = 0.0;      // outlier distance floor
  double tolerance = 0.0;  // convergence motion
  double cycle = 0.0;      // cycle spread (IcpOptions::cycle_tolerance)
};

Source make_source(const Surface& s, const IcpOptions& opt, size_t stride) {
  Source src;
  const std::vector<Vec3> normals = vertex_normals(s);
  for (size_t i = 0; i < s.vertex_count(); i += stride) {
    src.points.push_back(s.positions[i]);
    src.normals.push_back(normals[i]);
  }
  const double diag = diagonal(s.positions);
  src.floor = opt.min_outlier_distance > 0 ? opt.min_outlier_distance : 1e-4 * diag;
  src.tolerance = opt.convergence * std::max(diag, 1e-300);
  src.cycle = opt.cycle_tolerance * diag;
  return src;
}

// Pairs the source under r.transform; fills inliers and RMS. Empty when too few inliers.
std::vector<Pair> pair_and_measure(const Source& src, const Target& target, const IcpOptions& opt,
                                   std::vector<Vec3>& moved, IcpResult& r) {
  for (size_t i = 0; i < moved.size(); ++i) moved[i] = r.transform.apply(src.points[i]);
  std::vector<Pair> pairs =
      pair_points(moved, src.normals, r.transform.rotation, target, opt, src.floor);
  r.inliers = pairs.size();
  r.inlier_fraction = double(pairs.size()) / double(moved.size());
  if (pairs.size() < 6 || r.inlier_fraction < opt.min_inlier_fraction) return {};
  double plane = 0, point = 0;
  for (const Pair& x : pairs) {
    plane += std::pow((x.p - x.q).dot(x.n), 2);
    point += x.distance * x.distance;
  }
  r.rms = std::sqrt(plane / double(pairs.size()));
  r.rms_point = std::sqrt(point / double(pairs.size()));
  return pairs;
}

// Gelfand et al. 2003: eigenvalue ratio of the scale-free point-to-plane covariance.
double stability(const std::vector<Pair>& pairs) {
  if (pairs.size() < 6) return 0.0;
  Vec3 centre = Vec3::Zero();
  for (const Pair& x : pairs) centre += x.p;
  centre /= double(pairs.size());
  double radius2 = 0;
  for (const Pair& x : pairs) radius2 += (x.p - centre).squaredNorm();
  const double scale = std::sqrt(radius2 / double(pairs.size()));
  if (!(scale > 0)) return 0.0;
  Mat6 A = Mat6::Zero();
  for (const Pair& x : pairs) {
    Vec6 j;
    j << ((x.p - centre) / scale).cross(x.n), x.n;
    A += j * j.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(A, Eigen::EigenvaluesOnly);
  const double top = eig.eigenvalues()[5];
  return top > 0 ? std::max(0.0, eig.eigenvalues()[0]) / top : 0.0;
}

// The last iterates of an ICP run with their scores, to detect a cycle (see IcpOptions).
class CycleWindow {
 public:
  CycleWindow(const Source& src, int size) : src_(src), size_(size_t(std::max(size, 2))) {}
  // Adds an iterate; true when the window is full and within the cycle spread of its best,
  // which `best` then receives.
  bool add(const RigidTransform& x, double score, RigidTransform& best) {
    if (!(src_.cycle > 0.0)) return false;
    window_.push_back({x, score});
    if (window_.size() > size_) window_.erase(window_.begin());
    if (window_.size() < size_) return false;
    const auto& top = *std::min_element(window_.begin(), window_.end(), [](auto& a, auto& b) {
      return a.second < b.second;
    });
    for (const auto& [y, score_y] : window_)
      for (const Vec3& p : src_.points)
        if ((y.apply(p) - top.first.apply(p)).norm() > src_.cycle) return false;
    best = top.first;
    return true;
  }

 private:
  const Source& src_;
  size_t size_;
  std::vector<std::pair<RigidTransform, double>> window_;
};

IcpResult run_icp(const Source& src, const Target& target, const RigidTransform& initial,
                  const IcpOptions& opt, const IcpConstraint* c) {
  IcpResult r;
  r.transform = initial;
  std::vector<Vec3> moved(src.points.size());
  CycleWindow cycle(src, opt.cycle_window);
  for (r.iterations = 0; r.iterations < opt.max_iterations; ++r.iterations) {
    const std::vector<Pair> pairs = pair_and_measure(src, target, opt, moved, r);
    if (pairs.empty()) break;
    if (cycle.add(r.transform, r.rms_point / r.inlier_fraction, r.transform)) {
      r.converged = true;
      break;
    }
    // The symmetric step rotates both halves about the pairs' centroid (Rusinkiewicz 2019);
    // point-to-plane keeps the thesis's linearisation about the origin.
    Vec3 centre = Vec3::Zero();
    if (opt.objective != IcpObjective::kPointToPlane) {
      for (const Pair& x : pairs) centre += x.p;
      centre /= double(pairs.size());
    }
    Mat6 A;
    Vec6 b;
    accumulate(pairs, c, r.transform, opt, centre, A, b);
    const RigidTransform step = solve_step(A, b, opt.objective, centre);
    double motion = 0;
    for (const Vec3& p : moved) motion = std::max(motion, (step.apply(p) - p).norm());
    r.transform = step * r.transform;
    if (motion <= src.tolerance) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  // Report the RMS and inliers of the final transform.
  const std::vector<Pair> last = pair_and_measure(src, target, opt, moved, r);
  if (last.empty()) r.converged = false;
  r.stability = stability(last);
  return r;
}

// The library boundary of ICP: runs `body`, turns exceptions (Eigen, nanoflann, allocation)
// into a Status and refuses a non-finite transform.
template <class Body>
StatusOr<IcpResult> at_boundary(const Body& body) {
  try {
    IcpResult r = body();
    if (!r.transform.rotation.allFinite() || !r.transform.translation.allFinite())
      return internal_error("icp: non-finite transform");
    return r;
  } catch (const std::bad_alloc&) {
    return limit_exceeded("icp: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("icp: ") + e.what());
  }
}

// ICP of `source` against a built target (icp_align's sampling of the source).
IcpResult align_to(const Surface& source, const Target& t, const RigidTransform& initial,
                   const IcpOptions& opt, const IcpConstraint* c) {
  const size_t n = source.vertex_count(), cap = opt.max_source_points;
  const size_t stride = cap > 0 && n > cap ? (n + cap - 1) / cap : 1;
  return run_icp(make_source(source, opt, stride), t, initial, opt, c);
}

StatusOr<IcpResult> guarded_icp(const Surface& source, const Surface& target,
                                const RigidTransform& initial, const IcpOptions& opt,
                                const IcpConstraint* c) {
  MC_RETURN_IF_ERROR(check_inputs(source, target, c));
  return at_boundary([&] {
    const Target t(target, opt.objective != IcpObjective::kPointToPlane);
    return align_to(source, t, initial, opt, c);
  });
}

// Area-weighted normal and covariance of the triangles within `radius` of the seed.
void local_moments(const Patch& patch, double radius, Vec3& normal, Eigen::Matrix3d& cov) {
  const Surface& m = patch.mesh;
  const bool all = radius <= 0 || patch.vertex_distance.size() != m.vertex_count();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  Vec3 first = Vec3::Zero();
  normal.setZero();
  double area = 0;
  for (uint32_t t = 0; t < m.triangle_count(); ++t) {
    if (!all) {
      const Tri& tri = m.triangles[t];
      if (std::max({patch.vertex_distance[tri[0]], patch.vertex_distance[tri[1]],
                    patch.vertex_distance[tri[2]]}) > radius)
        continue;
    }
    const Vec3 a = m.corner(t, 0), b = m.corner(t, 1), c = m.corner(t, 2);
    const double ta = m.triangle_area(t);
    const Vec3 mid = (a + b + c) / 3.0;
    // Exact second moment of a triangle: A/12 (9 m m^T + a a^T + b b^T + c c^T).
    second += ta / 12.0 * (9 * mid * mid.transpose() + a * a.transpose() + b * b.transpose() +
                           c * c.transpose());
    first += ta * mid;
    normal += m.triangle_cross(t);
    area += ta;
  }
  if (area <= 0) {
    cov.setZero();
    return;
  }
  const Vec3 mean = first / area;
  cov = second / area - mean * mean.transpose();
  normal.normalize();
}

}  // namespace

double rotation_angle_between(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = ((a.transpose() * b).trace() - 1.0) / 2.0;
  return std::acos(std::clamp(c, -1.0, 1.0));
}

StatusOr<IcpResult> icp_align(const Surface& source, const Surface& target,
                              const RigidTransform& initial, const IcpOptions& options,
                              const IcpConstraint* constraint) {
  return guarded_icp(source, target, initial, options, constraint);
}

// The vertex normals are made whatever the objective, so one target serves both.
struct IcpTarget::Impl {
  explicit Impl(const Surface& s) : target(s, true) {}
  Target target;
};

IcpTarget::IcpTarget(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
IcpTarget::IcpTarget(IcpTarget&&) noexcept = default;
IcpTarget& IcpTarget::operator=(IcpTarget&&) noexcept = default;
IcpTarget::~IcpTarget() = default;

StatusOr<IcpTarget> IcpTarget::make(const Surface& target) {
  MC_RETURN_IF_ERROR(check_target(target));
  try {
    return IcpTarget(std::make_unique<Impl>(target));
  } catch (const std::bad_alloc&) {
    return limit_exceeded("icp: out of memory");
  } catch (const std::exception& e) {
    return internal_error(std::string("icp: ") + e.what());
  }
}

const Surface& IcpTarget::surface() const { return impl_->target.surface(); }

StatusOr<IcpResult> icp_align(const Surface& source, const IcpTarget& target,
                              const RigidTransform& initial, const IcpOptions& options,
                              const IcpConstraint* constraint) {
  MC_RETURN_IF_ERROR(check_source(source, constraint));
  return at_boundary(
      [&] { return align_to(source, target.impl_->target, initial, options, constraint); });
}

Eigen::Matrix3d seed_frame(const Patch& patch, double radius, bool* ambiguous) {
  Vec3 n;
  Eigen::Matrix3d cov;
  local_moments(patch, radius, n, cov);
  if (!n.allFinite() || n.squaredNorm() == 0) n = Vec3::UnitZ();
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - n * n.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(proj * cov * proj);
  // Eigenvalues ascending: [0] ~ 0 along n, [1] and [2] in the plane.
  Vec3 e1 = proj * eig.eigenvectors().col(2);
  if (!e1.allFinite() || e1.norm() < 1e-12) e1 = n.unitOrthogonal();
  e1.normalize();
  if (ambiguous) *ambiguous = eig.eigenvalues()[1] > 0.75 * eig.eigenvalues()[2];
  Eigen::Matrix3d f;
  f.col(0) = e1;
  f.col(1) = n.cross(e1);
  f.col(2) = n;
  return f;
}

std::vector<RigidTransform> seed_alignments(const Patch& source, const Patch& target) {
  // Both frames over the same geodesic radius: the source patch's extent.
  const double radius = source.radius;
  bool amb_s = false, amb_t = false;
  const Eigen::Matrix3d fs = seed_frame(source, radius, &amb_s);
  const Eigen::Matrix3d ft = seed_frame(target, radius, &amb_t);
  const int steps = (amb_s || amb_t) ? 8 : 2;
  std::vector<RigidTransform> out;
  for (int k = 0; k < steps; ++k) {
    const Eigen::Matrix3d spin =
        Eigen::AngleAxisd(2 * M_PI * k / steps, Vec3::UnitZ()).toRotationMatrix();
    RigidTransform x;
    x.rotation = ft * spin * fs.transpose();
    x.translation = target.seed_position - x.rotation * source.seed_position;
    out.push_back(x);
  }
  return out;
}

namespace {

// One candidate start of the coarse pass, with its score after the iterations run so far.
struct Scored {
  RigidTransform transform;
  double score = INFINITY;
};

// Runs `iterations` coarse iterations from each candidate; the score is the point RMS over
// the inlier fraction (so a candidate cannot win by rejecting pairs), infinite when too few
// pairs survive. Returns the candidates sorted by score, best first.
std::vector<Scored> coarse_round(std::vector<Scored> candidates, const Source& sampled,
                                 const Target& t, IcpOptions coarse, int iterations,
                                 const IcpConstraint* constraint) {
  coarse.max_iterations = iterations;
  for (Scored& c : candidates) {
    const IcpResult r = run_icp(sampled, t, c.transform, coarse, constraint);
    c.transform = r.transform;
    c.score = r.inliers < 6 || r.inlier_fraction < coarse.min_inlier_fraction
                  ? INFINITY
                  : r.rms_point / r.inlier_fraction;
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Scored& a, const Scored& b) { return a.score < b.score; });
  return candidates;
}

}  // namespace

StatusOr<IcpResult> icp_from_seeds(const Patch& source, const Patch& target,
                                   const IcpOptions& options, const IcpConstraint* constraint) {
  MC_RETURN_IF_ERROR(check_inputs(source.mesh, target.mesh, constraint));
  // Coarse pass on about 100 source vertices, by successive halving: every candidate runs 3
  // iterations; those within twice the best score (at most two) run 5 more; the best one
  // then runs to convergence on all source vertices. A wrong in-plane axis sign is already
  // far off after 3 iterations (spec/MATCHING.md, "ICP").
  IcpOptions coarse = options;
  return at_boundary([&] {
    const Target t(target.mesh, options.objective != IcpObjective::kPointToPlane);
    const size_t stride = std::max<size_t>(1, source.mesh.vertex_count() / 100);
    const Source sampled = make_source(source.mesh, coarse, stride);
    std::vector<Scored> candidates;
    for (const RigidTransform& start : seed_alignments(source, target))
      candidates.push_back({start, INFINITY});
    const RigidTransform first = candidates.front().transform;
    const int first_round = std::min(options.max_iterations, 3);
    candidates = coarse_round(std::move(candidates), sampled, t, coarse, first_round, constraint);
    size_t keep = 0;
    while (keep < std::min<size_t>(2, candidates.size()) &&
           candidates[keep].score <= 2.0 * candidates.front().score)
      ++keep;
    candidates.resize(keep);
    const int second_round = std::min(options.max_iterations, 8) - first_round;
    if (candidates.size() > 1 && second_round > 0)
      candidates = coarse_round(std::move(candidates), sampled, t, coarse, second_round, constraint);
    const RigidTransform best = candidates.empty() || !std::isfinite(candidates.front().score)
                                    ? first
                                    : candidates.front().transform;
    return run_icp(make_source(source.mesh, options, 1), t, best, options, constraint);
  });
}

}  // namespace mc::match
