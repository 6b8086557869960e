// The bijective map between a source and a target patch (thesis §4.2, last paragraphs of
// "Parametrization and bijective mapping"): a source surface point (triangle + barycentrics)
// goes to its aligned source parametrization coordinate, which is located in the target
// parametrization and read back as a target surface point; the inverse runs the same way.
// Point location uses a uniform grid over the planar triangles (bucketing as in Akman,
// Franklin et al., "Geometric computing and uniform grid technique", 1989).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/parameterize.h"

namespace mc::match {

// Uniform grid over the bounding boxes of planar triangles. Memory is bounded: the grid is
// coarsened until the cell references stay within 64 per triangle.
class TriangleGrid {
 public:
  TriangleGrid() = default;
  // `uv` and `triangles` must outlive the grid and hold valid indices (PatchMap checks).
  TriangleGrid(std::span<const Vec2> uv, std::span<const Tri> triangles);

  // Triangles whose bounding box may overlap [lo, hi] (each once, unordered). Not safe to call
  // concurrently on one grid (it keeps a visit stamp).
  void candidates(const Vec2& lo, const Vec2& hi, std::vector<uint32_t>& out) const;

  // The triangle containing p (barycentrics >= -eps, relative), preferring the one where p
  // lies deepest inside; barycentrics are clamped into the triangle. nullopt when none.
  std::optional<SurfacePoint> locate(const Vec2& p, double eps = 1e-9) const;

 private:
  size_t cell_x(double x) const;
  size_t cell_y(double y) const;
  std::span<const Vec2> uv_;
  std::span<const Tri> tris_;
  Vec2 lo_ = Vec2::Zero();
  double cell_ = 1.0;
  size_t nx_ = 0, ny_ = 0;
  std::vector<uint32_t> offsets_, items_;
  mutable std::vector<uint32_t> stamp_;
  mutable uint32_t epoch_ = 0;
};

// Barycentrics (w0, w1, w2) of p in the planar triangle (a, b, c); w sums to 1.
Eigen::Vector3d planar_barycentrics(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c);

class PatchMap {
 public:
  // Source uv must be the aligned source parametrization; both planar triangulations must
  // be counter-clockwise. Fails with kInvalidArgument on out-of-range indices or sizes.
  static StatusOr<PatchMap> create(std::vector<Vec2> source_uv, std::vector<Tri> source_tris,
                                   std::vector<Vec2> target_uv, std::vector<Tri> target_tris);
  PatchMap(PatchMap&&) = default;
  PatchMap& operator=(PatchMap&&) = default;

  // nullopt when the point's image falls outside the other parametrization (or the input
  // triangle id is out of range).
  std::optional<SurfacePoint> to_target(const SurfacePoint& source_point) const;
  std::optional<SurfacePoint> to_source(const SurfacePoint& target_point) const;

  Vec2 source_uv(const SurfacePoint& p) const { return interpolate(source_uv_, source_tris_, p); }
  Vec2 target_uv(const SurfacePoint& p) const { return interpolate(target_uv_, target_tris_, p); }

 private:
  PatchMap() = default;
  static Vec2 interpolate(const std::vector<Vec2>& uv, const std::vector<Tri>& tris,
                          const SurfacePoint& p);
  std::vector<Vec2> source_uv_, target_uv_;
  std::vector<Tri> source_tris_, target_tris_;
  TriangleGrid source_grid_, target_grid_;
};

}  // namespace mc::match
