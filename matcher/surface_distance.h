// Surface-to-surface distances: the error measures the benchmark (bench/mcbench) reports for a
// decoded frame against its original, and the tests use to bound a round trip.
//
// Thesis §4.3 names the Hausdorff distance of Aspert, Santa-Cruz and Ebrahimi, "MESH:
// measuring errors between surfaces using the Hausdorff distance" (ICME 2002, [ASCE02]) as
// the standard error between two triangulated surfaces and keeps its own mapped-point error
// (eqs. 4.14-4.19) for matched patches; this file is the former, for whole frames whose
// points are not mapped to each other. Following Metro (Cignoni, Rocchini and Scopigno,
// "Metro: measuring error on simplified surfaces", CGF 1998) the distances are exact
// point-to-triangle distances (matcher/closest_point) from each surface's vertices and from
// area-weighted random samples, in both directions. The point-cloud PSNRs are those of the
// MPEG metric software (Tian, Ochimizu, Feng, Cohen and Vetro, "Geometric distortion metrics
// for point cloud compression", ICIP 2017): D1 point-to-point and D2 point-to-plane mean
// squared errors between the two sampled point sets, the worse direction, with a caller-given
// peak (the benchmark passes the original frame's bounding-box diagonal).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::match {

struct SamplingOptions {
  // Area-weighted random samples on the surface, besides its vertices.
  uint32_t samples = 20000;
  uint64_t seed = 1;  // the same seed gives the same samples on every platform
  int threads = 0;    // for the distance queries (0: all cores); results do not depend on it
};

inline constexpr uint32_t kMaxDistanceSamples = 50'000'000;

// Distances from one surface's points to the other surface.
struct OneSidedDistance {
  double vertex_max = 0;   // largest vertex-to-surface distance
  double sample_max = 0;   // largest sample-to-surface distance
  double sample_mean = 0;  // mean over the area-weighted samples (an area integral estimate;
                           // over the vertices when SamplingOptions::samples is 0)
  double sample_rms = 0;   // root mean square, over the same points
  double d1_mse = 0;       // mean squared distance to the nearest point of the other cloud
  double d2_mse = 0;       // the same, projected on the other point's normal
  double max() const { return vertex_max > sample_max ? vertex_max : sample_max; }
};

struct SurfaceDistance {
  OneSidedDistance a_to_b;  // points of a to surface b
  OneSidedDistance b_to_a;
  double hausdorff = 0;  // max over both directions of vertex and sample distances
  double rms = 0;        // the larger of the two one-sided sample RMS
  double peak = 0;       // the PSNR peak the caller gave
  double d1_psnr = 0;    // 10 log10(peak^2 / max(d1_mse both ways)); +inf when equal
  double d2_psnr = 0;
};

// A surface prepared for distance queries: a closest-point finder over its triangles, its
// vertices and samples with their normals, and a k-d tree of those points. Immutable once
// built.
class SurfaceIndex {
 public:
  // Fails on an empty surface, non-finite positions, out-of-range indices, or a surface
  // whose triangles all have zero area. Zero-area triangles are left out of the tree.
  static StatusOr<SurfaceIndex> build(const Surface& surface, const SamplingOptions& options = {});

  SurfaceIndex(SurfaceIndex&&) noexcept;
  SurfaceIndex& operator=(SurfaceIndex&&) noexcept;
  ~SurfaceIndex();

  uint64_t vertex_count() const;
  uint64_t sample_count() const;
  double area() const;

  struct Impl;

 private:
  friend StatusOr<SurfaceDistance> surface_distance(const SurfaceIndex& a, const SurfaceIndex& b,
                                                    double peak);
  explicit SurfaceIndex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

StatusOr<SurfaceDistance> surface_distance(const SurfaceIndex& a, const SurfaceIndex& b,
                                           double peak);

// Builds both indices with `options` and measures.
StatusOr<SurfaceDistance> surface_distance(const Surface& a, const Surface& b, double peak,
                                           const SamplingOptions& options = {});

// The Hausdorff distance of `a` and `b` measured on a regular grid of `intervals` intervals per
// side on every triangle of each (its corners, points along its edges and inside), against the
// other surface exactly: MESH's sampling (Aspert et al. 2002, above), not random. A distance to
// a piecewise-flat surface peaks over its creases and vertices, often between random samples
// and a coarse grid's points; a fine grid finds such a peak to within about the grid interval
// times the crease angle. Cost: (intervals + 1) (intervals + 2) / 2 queries per triangle, in
// parallel; the result does not depend on the thread count. kInvalidArgument for `intervals`
// outside 1..kMaxGridIntervals; the errors of ClosestPointFinder::build() for a surface
// without a triangle of positive area or with out-of-range indices. Positions must be finite
// (SurfaceIndex::build() checks that; the decoder's output is).
inline constexpr uint32_t kMaxGridIntervals = 256;
StatusOr<double> grid_hausdorff(const Surface& a, const Surface& b, uint32_t intervals,
                                int threads = 0);

// A point drawn on a surface and the triangle it lies on.
struct AreaSample {
  Vec3 point = Vec3::Zero();
  uint32_t triangle = 0;
};

// `count` area-weighted random points on the triangles of `s` with positive area: the samples
// SurfaceIndex::build() draws for the same seed. Empty when no triangle has area. The caller
// checks `s` (indices in range) and bounds `count`.
std::vector<AreaSample> area_samples(const Surface& s, uint32_t count, uint64_t seed);

}  // namespace mc::match
