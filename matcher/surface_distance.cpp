// Surface-to-surface distances (see surface_distance.h): exact point-to-triangle distances
// with matcher/closest_point's bounding volume hierarchy, nearest cloud points with a nanoflann
// k-d tree, and area-weighted samples drawn by the square-root warp of Osada, Funkhouser,
// Chazelle and Dobkin, "Shape distributions" (ACM TOG 2002, eq. 1).
#include "matcher/surface_distance.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "base/parallel.h"
#include "matcher/closest_point.h"
#include "matcher/point_kd_tree.h"

namespace mc::match {
namespace {

// splitmix64 (Steele, Lea and Flood, OOPSLA 2014): the same samples on every platform.
class SplitMix {
 public:
  explicit SplitMix(uint64_t seed) : state_(seed) {}
  double uniform() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }

 private:
  uint64_t state_;
};

Status check_surface(const Surface& s) {
  if (s.triangles.empty()) return invalid_argument("surface distance: surface has no triangle");
  for (const Vec3& p : s.positions)
    if (!p.allFinite()) return invalid_argument("surface distance: non-finite position");
  for (const Tri& t : s.triangles)
    for (uint32_t i : t)
      if (i >= s.positions.size())
        return invalid_argument("surface distance: triangle index out of range");
  return Status();
}

}  // namespace

struct SurfaceIndex::Impl {
  std::optional<ClosestPointFinder> finder;  // over the triangles of positive area
  std::vector<Vec3> points;   // used vertices first, then samples
  std::vector<Vec3> normals;  // unit normal per point (zero for a vertex without one)
  uint64_t vertices = 0;
  double area = 0;
  int threads = 0;  // for queries from this surface's points (SamplingOptions::threads)
  PointCloud cloud;
  std::unique_ptr<PointKdTree> kd_tree;
};

namespace {

void add_used_vertices(const Surface& s, SurfaceIndex::Impl& impl) {
  std::vector<uint8_t> used(s.positions.size(), 0);
  for (const Tri& t : s.triangles)
    for (uint32_t i : t) used[i] = 1;
  const std::vector<Vec3> normals = vertex_normals(s);
  for (size_t i = 0; i < s.positions.size(); ++i) {
    if (!used[i]) continue;
    impl.points.push_back(s.positions[i]);
    impl.normals.push_back(normals[i]);
  }
  impl.vertices = impl.points.size();
}

// Samples are drawn in proportion to area (zero-area triangles get none).
void add_area_and_samples(const Surface& s, uint32_t samples, uint64_t seed,
                          SurfaceIndex::Impl& impl) {
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    const double a = s.triangle_area(t);
    if (a > 0) impl.area += a;
  }
  for (const AreaSample& sample : area_samples(s, samples, seed)) {
    impl.points.push_back(sample.point);
    impl.normals.push_back(s.triangle_cross(sample.triangle).normalized());
  }
}

struct Partial {
  double vertex_max = 0, sample_max = 0, d1 = 0, d2 = 0;
  double sum[2] = {0, 0}, sq[2] = {0, 0};  // [0] vertices, [1] samples
};

// Distances from every point of `from` to the surface and the cloud of `to`. The queries run
// in parallel over blocks of points, each point's into its own slot, and the sums are taken in
// point order, so the result does not depend on the thread count (and the extra memory on the
// point count).
OneSidedDistance one_sided(const SurfaceIndex::Impl& from, const SurfaceIndex::Impl& to) {
  constexpr size_t kBlock = size_t(1) << 16;
  const size_t n = from.points.size();
  const int threads = thread_count(from.threads);
  std::vector<double> dist, point_d1, point_d2;
  Partial p;
  for (size_t first = 0; first < n; first += kBlock) {
    const size_t count = std::min(kBlock, n - first);
    dist.assign(count, 0.0);
    point_d1.assign(count, 0.0);
    point_d2.assign(count, 0.0);
    parallel_ranges(count, threads, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k) {
        const Vec3& q = from.points[first + k];
        dist[k] = to.finder->closest(q).distance;
        uint32_t nearest = 0;
        double d1 = 0;
        to.kd_tree->knnSearch(q.data(), 1, &nearest, &d1);
        const double along = (q - to.points[nearest]).dot(to.normals[nearest]);
        point_d1[k] = d1;
        point_d2[k] = to.normals[nearest].squaredNorm() > 0 ? along * along : d1;
      }
    });
    for (size_t k = 0; k < count; ++k) {
      const double d = dist[k];
      const int is_sample = first + k < from.vertices ? 0 : 1;
      double& m = is_sample ? p.sample_max : p.vertex_max;
      m = std::max(m, d);
      p.sum[is_sample] += d;
      p.sq[is_sample] += d * d;
      p.d1 += point_d1[k];
      p.d2 += point_d2[k];
    }
  }
  OneSidedDistance out;
  out.vertex_max = p.vertex_max;
  out.sample_max = p.sample_max;
  // Without samples the mean and RMS fall back to the vertices.
  const size_t samples = from.points.size() - from.vertices;
  const int set = samples > 0 ? 1 : 0;
  const double count = double(samples > 0 ? samples : from.vertices);
  out.sample_mean = p.sum[set] / count;
  out.sample_rms = std::sqrt(p.sq[set] / count);
  out.d1_mse = p.d1 / double(from.points.size());
  out.d2_mse = p.d2 / double(from.points.size());
  return out;
}

double psnr(double peak, double mse) {
  if (mse <= 0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(peak * peak / mse);
}

}  // namespace

std::vector<AreaSample> area_samples(const Surface& s, uint32_t count, uint64_t seed) {
  std::vector<uint32_t> kept;
  std::vector<double> cumulative;
  double area = 0.0;
  for (uint32_t t = 0; t < s.triangle_count(); ++t) {
    const double a = s.triangle_area(t);
    if (!(a > 0)) continue;
    area += a;
    kept.push_back(t);
    cumulative.push_back(area);
  }
  std::vector<AreaSample> out;
  if (kept.empty()) return out;
  out.reserve(count);
  SplitMix rng(seed);
  for (uint32_t k = 0; k < count; ++k) {
    const double r = rng.uniform() * area;
    size_t j =
        size_t(std::upper_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin());
    j = std::min(j, kept.size() - 1);
    const uint32_t t = kept[j];
    const double s1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
    out.push_back(
        {(1 - s1) * s.corner(t, 0) + s1 * (1 - r2) * s.corner(t, 1) + s1 * r2 * s.corner(t, 2), t});
  }
  return out;
}

SurfaceIndex::SurfaceIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;
SurfaceIndex::~SurfaceIndex() = default;

uint64_t SurfaceIndex::vertex_count() const { return impl_->vertices; }
uint64_t SurfaceIndex::sample_count() const { return impl_->points.size() - impl_->vertices; }
double SurfaceIndex::area() const { return impl_->area; }

StatusOr<SurfaceIndex> SurfaceIndex::build(const Surface& surface, const SamplingOptions& options) {
  MC_RETURN_IF_ERROR(check_surface(surface));
  if (options.samples > kMaxDistanceSamples)
    return invalid_argument("surface distance: more than " + std::to_string(kMaxDistanceSamples) +
                            " samples");
  try {
    auto impl = std::make_unique<Impl>();
    impl->threads = options.threads;
    add_used_vertices(surface, *impl);
    add_area_and_samples(surface, options.samples, options.seed, *impl);
    StatusOr<ClosestPointFinder> finder = ClosestPointFinder::build(surface);
    if (!finder.ok()) return invalid_argument("surface distance: every triangle has zero area");
    impl->finder.emplace(std::move(*finder));
    impl->cloud.points = &impl->points;
    impl->kd_tree = std::make_unique<PointKdTree>(3, impl->cloud,
                                             nanoflann::KDTreeSingleIndexAdaptorParams(16));
    return SurfaceIndex(std::move(impl));
  } catch (const std::exception& e) {
    return internal_error(std::string("surface distance: ") + e.what());
  }
}

StatusOr<SurfaceDistance> surface_distance(const SurfaceIndex& a, const SurfaceIndex& b,
                                           double peak) {
  if (!(peak > 0) || !std::isfinite(peak))
    return invalid_argument("surface distance: the PSNR peak must be positive and finite");
  try {
    SurfaceDistance d;
    d.a_to_b = one_sided(*a.impl_, *b.impl_);
    d.b_to_a = one_sided(*b.impl_, *a.impl_);
    d.hausdorff = std::max(d.a_to_b.max(), d.b_to_a.max());
    d.rms = std::max(d.a_to_b.sample_rms, d.b_to_a.sample_rms);
    d.peak = peak;
    d.d1_psnr = psnr(peak, std::max(d.a_to_b.d1_mse, d.b_to_a.d1_mse));
    d.d2_psnr = psnr(peak, std::max(d.a_to_b.d2_mse, d.b_to_a.d2_mse));
    return d;
  } catch (const std::exception& e) {
    return internal_error(std::string("surface distance: ") + e.what());
  }
}

StatusOr<SurfaceDistance> surface_distance(const Surface& a, const Surface& b, double peak,
                                           const SamplingOptions& options) {
  SamplingOptions other = options;
  other.seed = options.seed + 1;  // independent samples on the second surface
  // The two indexes are independent: built side by side where there are threads.
  std::optional<StatusOr<SurfaceIndex>> ia, ib;
  parallel_ranges(
      2, thread_count(options.threads),
      [&](size_t begin, size_t end) {
        for (size_t k = begin; k < end; ++k)
          (k == 0 ? ia : ib).emplace(SurfaceIndex::build(k == 0 ? a : b, k == 0 ? options : other));
      },
      1);
  if (!ia->ok()) return ia->status();
  if (!ib->ok()) return ib->status();
  return surface_distance(**ia, **ib, peak);
}

namespace {

// The largest distance from the grid points of every triangle of `from` to `to`: in parallel
// over the triangles, a maximum, so the same on any number of threads.
double largest_grid_distance(const Surface& from, const ClosestPointFinder& to, uint32_t n,
                             int threads) {
  return parallel_max(
      from.triangle_count(), threads,
      [&](size_t begin, size_t end) {
        double local = 0;
        for (size_t f = begin; f < end; ++f) {
          const Tri& t = from.triangles[f];
          const Vec3 &a = from.positions[t[0]], &b = from.positions[t[1]],
                     &c = from.positions[t[2]];
          for (uint32_t i = 0; i <= n; ++i)
            for (uint32_t j = 0; i + j <= n; ++j) {
              const double u = double(i) / double(n), v = double(j) / double(n);
              const Vec3 p = (1.0 - u - v) * a + u * b + v * c;
              local = std::max(local, to.closest(p).distance);
            }
        }
        return local;
      },
      64);
}

}  // namespace

StatusOr<double> grid_hausdorff(const Surface& a, const Surface& b, uint32_t intervals,
                                int threads) {
  if (intervals == 0 || intervals > kMaxGridIntervals)
    return invalid_argument("grid intervals must lie in 1.." + std::to_string(kMaxGridIntervals));
  try {
    MC_ASSIGN_OR_RETURN(ClosestPointFinder to_a, ClosestPointFinder::build(a));
    MC_ASSIGN_OR_RETURN(ClosestPointFinder to_b, ClosestPointFinder::build(b));
    const int n = thread_count(threads);
    return std::max(largest_grid_distance(a, to_b, intervals, n),
                    largest_grid_distance(b, to_a, intervals, n));
  } catch (const std::exception& e) {
    return internal_error(std::string("grid distance: ") + e.what());
  }
}

}  // namespace mc::match
