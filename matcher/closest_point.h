// Exact closest points on a triangle surface: a bounding volume hierarchy of its triangles
// (Ericson, "Real-Time Collision Detection", 2005, ch. 6). The codec's predictor measures with
// it how far a reused vertex lies from the new frame and which new triangles a reused region
// covers; surface_distance measures decoded frames with it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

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
  // The same point, found faster when `hint` (a hit of this finder) is near it: the search
  // starts from the hint's distance instead of the nearest triangle centre's.
  Hit closest(const Vec3& p, const Hit& hint) const;
  // The closest point when it is nearer than `distance`, otherwise none: a search that leaves
  // every subtree no nearer than that, so a point far from the surface costs a few box tests.
  std::optional<Hit> closest_within(const Vec3& p, double distance) const;
  // For a largest distance, where most points need not be measured exactly: a short walk from
  // the hint's triangle (to the triangles around the corner or edge where p projects, at most
  // 3 steps) and, when the nearest point found there is within `below`, that point (a point of
  // the surface, so an upper bound of the distance); otherwise the closest point, as closest().
  // So the distance returned is exact whenever it is above `below`.
  Hit closest_or_below(const Vec3& p, const Hit& hint, double below) const;

  struct Impl;

 private:
  explicit ClosestPointFinder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace mc::match
