// Exact closest points on a triangle surface: a CGAL AABB tree of its triangles (Alliez, Tayeb
// and Wormser, "3D fast intersection and distance computation", CGAL manual). The codec's
// predictor measures with it how far a reused vertex lies from the new frame and which new
// triangles a reused region covers.
#pragma once

#include <cstdint>
#include <memory>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::match {

class ClosestPointFinder {
 public:
  // Fails on a surface without a triangle of positive area or with out-of-range indices.
  // Zero-area triangles are left out. `surface` need not outlive the finder.
  static StatusOr<ClosestPointFinder> build(const Surface& surface);
  ClosestPointFinder(ClosestPointFinder&&) noexcept;
  ClosestPointFinder& operator=(ClosestPointFinder&&) noexcept;
  ~ClosestPointFinder();

  struct Hit {
    uint32_t triangle = 0;  // index in the surface given to build()
    Vec3 point = Vec3::Zero();
    double distance = 0.0;
  };
  // Safe to call from several threads at once.
  Hit closest(const Vec3& p) const;

  struct Impl;

 private:
  explicit ClosestPointFinder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mc::match
