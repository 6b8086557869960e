#include "matcher/closest_point.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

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
  std::vector<uint32_t> ids;  // tree triangle -> surface triangle
  Tree tree;
};

ClosestPointFinder::ClosestPointFinder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ClosestPointFinder::ClosestPointFinder(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder& ClosestPointFinder::operator=(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder::~ClosestPointFinder() = default;

StatusOr<ClosestPointFinder> ClosestPointFinder::build(const Surface& surface) {
  auto impl = std::make_unique<Impl>();
  const size_t nv = surface.vertex_count();
  for (uint32_t t = 0; t < surface.triangle_count(); ++t) {
    const Tri& tri = surface.triangles[t];
    if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv)
      return invalid_argument("closest points: triangle " + std::to_string(t) +
                              " indexes a missing vertex");
    const Vec3 cross = surface.triangle_cross(t);
    if (!(cross.squaredNorm() > 0.0) || !cross.allFinite()) continue;
    impl->triangles.emplace_back(to_cgal(surface.corner(t, 0)), to_cgal(surface.corner(t, 1)),
                                 to_cgal(surface.corner(t, 2)));
    impl->ids.push_back(t);
  }
  if (impl->triangles.empty())
    return invalid_argument("closest points: the surface has no triangle of positive area");
  impl->tree.insert(impl->triangles.cbegin(), impl->triangles.cend());
  impl->tree.build();
  impl->tree.accelerate_distance_queries();
  return ClosestPointFinder(std::move(impl));
}

ClosestPointFinder::Hit ClosestPointFinder::closest(const Vec3& p) const {
  const auto result = impl_->tree.closest_point_and_primitive(to_cgal(p));
  Hit hit;
  hit.point = Vec3(result.first.x(), result.first.y(), result.first.z());
  hit.triangle = impl_->ids[size_t(result.second - impl_->triangles.cbegin())];
  hit.distance = (hit.point - p).norm();
  return hit;
}

}  // namespace mc::match
