// The nanoflann k-d tree over a vector of points, shared by the stages that search nearest
// vertices or samples (ICP, patch pairs, surface distances). Internal to matcher/ (nanoflann
// is a private dependency of the library).
#pragma once

#include <nanoflann.hpp>

#include <cmath>
#include <vector>

#include "matcher/surface.h"

namespace mc::match {

// nanoflann's dataset interface over a std::vector<Vec3> that outlives the tree.
struct PointCloud {
  const std::vector<Vec3>* points = nullptr;
  size_t kdtree_get_point_count() const { return points->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][Eigen::Index(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using PointKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloud>,
                                        PointCloud, 3, uint32_t>;

// Closest point on a small surface (a patch): the triangles around its 8 nearest vertices
// (exact for reasonably shaped meshes; matcher/closest_point.h is the exact AABB search).
class NearbyClosestPoint {
 public:
  explicit NearbyClosestPoint(const Surface& s)
      : s_(s), cloud_{&s.positions}, tree_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10)),
        vt_(vertex_triangles(s)) {
    tree_.buildIndex();
  }
  SurfacePoint query(const Vec3& p) const {
    constexpr size_t kK = 8;
    uint32_t idx[kK];
    double d2[kK];
    const size_t n = tree_.knnSearch(p.data(), kK, idx, d2);
    SurfacePoint best;
    double best_d = HUGE_VAL;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t t : vt_.of(idx[i])) {
        const TriangleProjection w =
            project_on_triangle(p, s_.corner(t, 0), s_.corner(t, 1), s_.corner(t, 2));
        const SurfacePoint sp{t, w.u, w.v};
        const double d = (s_.point(sp) - p).squaredNorm();
        if (d < best_d) best_d = d, best = sp;
      }
    return best;
  }

 private:
  const Surface& s_;
  PointCloud cloud_;
  PointKdTree tree_;
  Adjacency vt_;
};

}  // namespace mc::match
