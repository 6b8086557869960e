// The nanoflann k-d tree over a vector of points, shared by the stages that search nearest
// vertices or samples (ICP, patch pairs, surface distances). Internal to matcher/ (nanoflann
// is a private dependency of the library).
#pragma once

#include <nanoflann.hpp>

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

}  // namespace mc::match
