// Exact closest points on a triangle surface (see closest_point.h): a bounding volume hierarchy
// of the surface's triangles, built top-down by splitting each node's triangles at the median of
// their centroids along the longest axis, and searched nearest box first with the distance
// found so far as the bound (Ericson, "Real-Time Collision Detection", 2005, sections 6.2 and
// 6.3.1); the point on one triangle is Ericson's section 5.1.5 (project_on_triangle()).
#include "matcher/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace mc::match {
namespace {

// Leaves hold at most this many triangles; the median split halves a node's triangles, so the
// depth is at most log2(triangles / kLeafTriangles) + 1 and a fixed stack serves any surface.
constexpr uint32_t kLeafTriangles = 4;
constexpr int kMaxDepth = 64;

struct Box {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void add(const Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  void add(const Box& b) {
    lo = lo.cwiseMin(b.lo);
    hi = hi.cwiseMax(b.hi);
  }
  // Squared distance from p to the box (0 inside): a lower bound of the distance to anything
  // in it.
  double squared_distance(const Vec3& p) const {
    const Vec3 d = (lo - p).cwiseMax(p - hi).cwiseMax(0.0);
    return d.squaredNorm();
  }
};

// An inner node's children are the next node and node `first`; a leaf holds `count` tree
// triangles from `first`.
struct Node {
  Box box;
  uint32_t first = 0;  // leaf: first tree triangle; inner: the second child
  uint32_t count = 0;  // 0 for an inner node
};

}  // namespace

struct ClosestPointFinder::Impl {
  // Tree triangles in leaf order: their corners and unit normal (the distance to the plane is a
  // bound from below that spares most projections; zero where the triangle is too thin for its
  // normal to be trusted, so that it is always projected).
  struct TreeTriangle {
    Vec3 a, b, c, normal;
  };
  std::vector<TreeTriangle> corners_of;
  std::vector<uint32_t> ids;      // tree triangle -> surface triangle
  std::vector<uint32_t> tree_of;  // surface triangle -> tree triangle (UINT32_MAX: left out)
  std::vector<Node> nodes;        // nodes[0] is the root
  std::vector<Vec3> positions;    // the surface's, for closest_or_below()
  std::vector<Tri> corners;       // surface triangle -> its vertices
  Adjacency vertex_triangles;     // vertex -> surface triangles

  // The nearest point of the surface to p, given a point of it at squared distance best_d2
  // (none: infinity).
  ClosestPointFinder::Hit search(const Vec3& p, ClosestPointFinder::Hit best, double best_d2) const;
};

namespace {

struct BuildItem {
  Box box;
  Vec3 centroid;
  uint32_t surface_triangle = 0;
};

// Builds the subtree over items[begin, end) depth first (a node's first child follows it).
void build_node(std::vector<BuildItem>& items, uint32_t begin, uint32_t end,
                std::vector<Node>& nodes) {
  const uint32_t index = uint32_t(nodes.size());
  nodes.emplace_back();
  Box box, centroids;
  for (uint32_t k = begin; k < end; ++k) {
    box.add(items[k].box);
    centroids.add(items[k].centroid);
  }
  nodes[index].box = box;
  if (end - begin <= kLeafTriangles) {
    nodes[index].first = begin;
    nodes[index].count = end - begin;
    return;
  }
  int axis = 0;
  (centroids.hi - centroids.lo).maxCoeff(&axis);
  const uint32_t mid = begin + (end - begin) / 2;
  // A total order (centroid, then triangle), so that the split does not depend on the sort.
  std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                   [axis](const BuildItem& a, const BuildItem& b) {
                     if (a.centroid[axis] != b.centroid[axis])
                       return a.centroid[axis] < b.centroid[axis];
                     return a.surface_triangle < b.surface_triangle;
                   });
  build_node(items, begin, mid, nodes);
  const uint32_t second = uint32_t(nodes.size());
  build_node(items, mid, end, nodes);
  nodes[index].first = second;
}

// The unit normal of (a, b, c), or zero where the angle at a is below about 1e-6 radians: the
// cross product's rounding error could then tilt it enough for the plane test to skip the
// nearest triangle.
Vec3 trusted_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, cross = e1.cross(e2);
  const double scale = e1.squaredNorm() * e2.squaredNorm();
  if (!(cross.squaredNorm() > 1e-12 * scale)) return Vec3::Zero();
  return cross.normalized();
}

}  // namespace

ClosestPointFinder::ClosestPointFinder(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ClosestPointFinder::ClosestPointFinder(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder& ClosestPointFinder::operator=(ClosestPointFinder&&) noexcept = default;
ClosestPointFinder::~ClosestPointFinder() = default;

StatusOr<ClosestPointFinder> ClosestPointFinder::build(const Surface& surface) {
  if (surface.triangle_count() >= (size_t(1) << 31))
    return invalid_argument("closest points: 2^31 triangles or more");
  auto impl = std::make_unique<Impl>();
  const size_t nv = surface.vertex_count();
  std::vector<BuildItem> items;
  for (uint32_t t = 0; t < surface.triangle_count(); ++t) {
    const Tri& tri = surface.triangles[t];
    if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv)
      return invalid_argument("closest points: triangle " + std::to_string(t) +
                              " indexes a missing vertex");
    const Vec3 cross = surface.triangle_cross(t);
    if (!(cross.squaredNorm() > 0.0) || !cross.allFinite()) continue;
    BuildItem item;
    for (int k = 0; k < 3; ++k) item.box.add(surface.corner(t, k));
    item.centroid = (surface.corner(t, 0) + surface.corner(t, 1) + surface.corner(t, 2)) / 3.0;
    item.surface_triangle = t;
    items.push_back(item);
  }
  if (items.empty())
    return invalid_argument("closest points: the surface has no triangle of positive area");
  impl->nodes.reserve(2 * (items.size() / kLeafTriangles + 1));
  build_node(items, 0, uint32_t(items.size()), impl->nodes);
  impl->tree_of.assign(surface.triangle_count(), UINT32_MAX);
  for (const BuildItem& item : items) {
    const uint32_t t = item.surface_triangle;
    impl->tree_of[t] = uint32_t(impl->ids.size());
    impl->ids.push_back(t);
    const Vec3 a = surface.corner(t, 0), b = surface.corner(t, 1), c = surface.corner(t, 2);
    impl->corners_of.push_back({a, b, c, trusted_normal(a, b, c)});
  }
  impl->positions = surface.positions;
  impl->corners = surface.triangles;
  impl->vertex_triangles = vertex_triangles(surface);
  return ClosestPointFinder(std::move(impl));
}

// The one long loop of the finder: a depth-first walk that visits the nearer child first and
// leaves a subtree as soon as its box is no nearer than the best point so far. Strict
// comparisons: of two triangles at one distance the first one met stays.
ClosestPointFinder::Hit ClosestPointFinder::Impl::search(const Vec3& p,
                                                         ClosestPointFinder::Hit best,
                                                         double best_d2) const {
  struct Pending {
    uint32_t node;
    double d2;
  };
  Pending stack[kMaxDepth];
  int size = 0;
  uint32_t node = 0;
  auto found = [&] {
    best.distance = (best.point - p).norm();  // NaN for a NaN query
    return best;
  };
  if (!(nodes[0].box.squared_distance(p) < best_d2)) return found();
  for (;;) {
    const Node& n = nodes[node];
    if (n.count > 0) {
      for (uint32_t k = n.first; k < n.first + n.count; ++k) {
        const auto& [a, b, c, normal] = corners_of[k];
        const double plane = normal.dot(p - a);
        if (!(plane * plane < best_d2)) continue;
        const Vec3 q = project_on_triangle(p, a, b, c).point(a, b, c);
        const double d2 = (q - p).squaredNorm();
        if (d2 < best_d2) {
          best_d2 = d2;
          best.triangle = ids[k];
          best.point = q;
        }
      }
    } else {
      uint32_t near = node + 1, far = n.first;
      double near_d2 = nodes[near].box.squared_distance(p);
      double far_d2 = nodes[far].box.squared_distance(p);
      if (far_d2 < near_d2) std::swap(near, far), std::swap(near_d2, far_d2);
      if (near_d2 < best_d2) {
        if (far_d2 < best_d2) stack[size++] = {far, far_d2};
        node = near;
        continue;
      }
    }
    // The next pending subtree that may still hold a nearer point.
    for (;;) {
      if (size == 0) return found();
      const Pending next = stack[--size];
      if (next.d2 < best_d2) {
        node = next.node;
        break;
      }
    }
  }
}

ClosestPointFinder::Hit ClosestPointFinder::closest(const Vec3& p) const {
  return impl_->search(p, Hit(), std::numeric_limits<double>::infinity());
}

std::optional<ClosestPointFinder::Hit> ClosestPointFinder::closest_within(const Vec3& p,
                                                                          double distance) const {
  Hit none;
  none.triangle = UINT32_MAX;
  if (!(distance > 0.0)) return std::nullopt;
  const Hit hit = impl_->search(p, none, distance * distance);
  if (hit.triangle == UINT32_MAX) return std::nullopt;
  return hit;
}

ClosestPointFinder::Hit ClosestPointFinder::closest(const Vec3& p, const Hit& hint) const {
  const uint32_t in_tree =
      hint.triangle < impl_->tree_of.size() ? impl_->tree_of[hint.triangle] : UINT32_MAX;
  if (in_tree == UINT32_MAX) return closest(p);
  // The hint's triangle gives the first bound: p's own nearest point on it.
  const auto& [a, b, c, normal] = impl_->corners_of[in_tree];
  Hit start;
  start.triangle = hint.triangle;
  start.point = project_on_triangle(p, a, b, c).point(a, b, c);
  return impl_->search(p, start, (start.point - p).squaredNorm());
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
