#include "matcher/closest_point.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace mc::match {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalPoint = Kernel::Point_3;
using CgalTriangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<CgalTriangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

CgalPoint to_cgal(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct ClosestPointFinder::Impl {
  std::vector<CgalTriangle> triangles;
  std::vector<uint32_t> ids;      // tree triangle -> surface triangle
  std::vector<uint32_t> tree_of;  // surface triangle -> tree triangle (UINT32_MAX: left out)
  std::vector<Vec3> positions;    // the surface's, for closest_or_below()
  std::vector<Tri> corners;       // surface triangle -> its vertices
  Adjacency vertex_triangles;     // vertex -> surface triangles
  Tree tree;
};

ClosestPointFinder::ClosestPointFinder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ClosestPointFinder::ClosestPointFinder(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder& ClosestPointFinder::operator=(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder::~ClosestPointFinder() = default;

StatusOr<ClosestPointFinder> ClosestPointFinder::build(const Surface& surface) {
  auto impl = std::make_unique<Impl>();
  const size_t nv = surface.vertex_count();
  impl->tree_of.assign(surface.triangle_count(), UINT32_MAX);
  for (uint32_t t = 0; t < surface.triangle_count(); ++t) {
    const Tri& tri = surface.triangles[t];
    if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv)
      return invalid_argument("closest points: triangle " + std::to_string(t) +
                              " indexes a missing vertex");
    const Vec3 cross = surface.triangle_cross(t);
    if (!(cross.squaredNorm() > 0.0) || !cross.allFinite()) continue;
    impl->triangles.emplace_back(to_cgal(surface.corner(t, 0)), to_cgal(surface.corner(t, 1)),
                                 to_cgal(surface.corner(t, 2)));
    impl->tree_of[t] = uint32_t(impl->ids.size());
    impl->ids.push_back(t);
  }
  if (impl->triangles.empty())
    return invalid_argument("closest points: the surface has no triangle of positive area");
  impl->positions = surface.positions;
  impl->corners = surface.triangles;
  impl->vertex_triangles = vertex_triangles(surface);
  impl->tree.insert(impl->triangles.cbegin(), impl->triangles.cend());
  impl->tree.build();
  impl->tree.accelerate_distance_queries();
  return ClosestPointFinder(std::move(impl));
}

namespace {

ClosestPointFinder::Hit to_hit(const ClosestPointFinder::Impl& impl, const Vec3& p,
                               const Tree::Point_and_primitive_id& result) {
  ClosestPointFinder::Hit hit;
  hit.point = Vec3(result.first.x(), result.first.y(), result.first.z());
  hit.triangle = impl.ids[size_t(result.second - impl.triangles.cbegin())];
  hit.distance = (hit.point - p).norm();
  return hit;
}

}  // namespace

ClosestPointFinder::Hit ClosestPointFinder::closest(const Vec3& p) const {
  return to_hit(*impl_, p, impl_->tree.closest_point_and_primitive(to_cgal(p)));
}

ClosestPointFinder::Hit ClosestPointFinder::closest(const Vec3& p, const Hit& hint) const {
  const uint32_t in_tree =
      hint.triangle < impl_->tree_of.size() ? impl_->tree_of[hint.triangle] : UINT32_MAX;
  if (in_tree == UINT32_MAX) return closest(p);
  const Tree::Point_and_primitive_id start(to_cgal(hint.point),
                                           impl_->triangles.cbegin() + in_tree);
  return to_hit(*impl_, p, impl_->tree.closest_point_and_primitive(to_cgal(p), start));
}

// A walk over the surface from the hint: the nearest point on a triangle lies on a corner or
// an edge where a neighbour may be nearer, so the triangles around that feature are tried,
// from the nearest one found, a few steps at most.
ClosestPointFinder::Hit ClosestPointFinder::closest_or_below(const Vec3& p, const Hit& hint,
                                                             double below) const {
  constexpr int kWalkSteps = 3;
  const Impl& impl = *impl_;
  if (hint.triangle >= impl.corners.size() || impl.tree_of[hint.triangle] == UINT32_MAX)
    return closest(p);
  auto project = [&](uint32_t t, Hit& out) {
    const Tri& tri = impl.corners[t];
    const Vec3 &a = impl.positions[tri[0]], &b = impl.positions[tri[1]],
               &c = impl.positions[tri[2]];
    const TriangleProjection pr = project_on_triangle(p, a, b, c);
    out.triangle = t;
    out.point = pr.point(a, b, c);
    out.distance = (out.point - p).norm();
    return pr.feature;
  };
  // project_on_triangle()'s features: corners 0-2, edges 3 (corners 0-1), 4 (1-2), 5 (2-0),
  // the inside 6.
  static constexpr int kFeatureCorners[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {2, 0}};
  Hit best;
  int feature = project(hint.triangle, best);
  for (int step = 0; step < kWalkSteps && best.distance > below && feature != 6; ++step) {
    const Tri& tri = impl.corners[best.triangle];
    const uint32_t from = best.triangle;
    int best_feature = feature;
    for (int k = 0; k < 2; ++k) {
      if (k == 1 && kFeatureCorners[feature][1] == kFeatureCorners[feature][0]) break;
      for (uint32_t t : impl.vertex_triangles.of(tri[size_t(kFeatureCorners[feature][k])])) {
        if (t == from || impl.tree_of[t] == UINT32_MAX) continue;
        Hit h;
        const int f = project(t, h);
        if (h.distance < best.distance) best = h, best_feature = f;
      }
    }
    if (best.triangle == from) break;
    feature = best_feature;
  }
  if (best.distance <= below) return best;
  return closest(p, best);
}

}  // namespace mc::match
