// bench_closest_point: speed of matcher/closest_point's exact closest-point queries, the inner
// loop of the encoder's predictor (its checks and fits measure every reused vertex and sample
// against the new frame) and of surface_distance. The finder is built over TARGET; the queries
// are the vertices of QUERIES (e.g. the next frame of a sequence), in their file order, or
// without QUERIES the centroids of TARGET's triangles moved along their normals by half of
// --below, outwards and inwards in turn (points near the surface, in a coherent order, as the
// predictor's are). It prints the build time and, best of
// --runs, the time per query of closest(), of closest() from the previous query's hit as the
// hint, and of closest_or_below() from that hit with `below` at --below (relative to the
// target's bounding-box diagonal, the predictor's tolerance by default), with a checksum of
// the distances so that two builds can be compared.
//
// Usage: bench_closest_point [--runs N] [--below REL] TARGET [QUERIES]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "codec/mesh.h"
#include "codec/mesh_io.h"
#include "matcher/closest_point.h"

namespace {

using namespace mc;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Best of `runs` of one pass over the queries; the pass returns its sum of distances.
double best_seconds(int runs, const std::function<double()>& pass, double& checksum) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < runs; ++r) {
    const auto start = Clock::now();
    checksum = pass();
    best = std::min(best, seconds_since(start));
  }
  return best;
}

int run(const std::string& target_path, const std::string& query_path, int runs, double below_rel) {
  auto target = read_mesh(target_path);
  if (!target.ok()) {
    std::fprintf(stderr, "bench_closest_point: %s\n", target.status().to_string().c_str());
    return 1;
  }
  const match::Surface surface = match::surface_from_arrays(target->positions, target->triangles);
  const double below = below_rel * bounding_box(*target).diagonal();
  std::vector<match::Vec3> points;
  if (query_path.empty()) {
    for (uint32_t t = 0; t < surface.triangle_count(); ++t) {
      const match::Vec3 n = surface.triangle_cross(t).normalized();
      const match::Vec3 c =
          (surface.corner(t, 0) + surface.corner(t, 1) + surface.corner(t, 2)) / 3.0;
      if (n.allFinite()) points.push_back(c + (t % 2 ? 0.5 : -0.5) * below * n);
    }
  } else {
    auto queries = read_mesh(query_path);
    if (!queries.ok()) {
      std::fprintf(stderr, "bench_closest_point: %s\n", queries.status().to_string().c_str());
      return 1;
    }
    for (const auto& p : queries->positions) points.emplace_back(p[0], p[1], p[2]);
  }
  if (points.empty()) {
    std::fprintf(stderr, "bench_closest_point: no query point\n");
    return 1;
  }
  const auto build_start = Clock::now();
  auto finder = match::ClosestPointFinder::build(surface);
  const double build_seconds = seconds_since(build_start);
  if (!finder.ok()) {
    std::fprintf(stderr, "bench_closest_point: %s\n", finder.status().to_string().c_str());
    return 1;
  }
  double plain_sum = 0, hinted_sum = 0, below_sum = 0;
  const double plain = best_seconds(
      runs,
      [&] {
        double sum = 0;
        for (const match::Vec3& p : points) sum += finder->closest(p).distance;
        return sum;
      },
      plain_sum);
  const double hinted = best_seconds(
      runs,
      [&] {
        double sum = 0;
        match::ClosestPointFinder::Hit last = finder->closest(points[0]);
        for (const match::Vec3& p : points) sum += (last = finder->closest(p, last)).distance;
        return sum;
      },
      hinted_sum);
  const double bounded = best_seconds(
      runs,
      [&] {
        double sum = 0;
        match::ClosestPointFinder::Hit last = finder->closest(points[0]);
        for (const match::Vec3& p : points)
          sum += (last = finder->closest_or_below(p, last, below)).distance;
        return sum;
      },
      below_sum);
  const double n = double(points.size());
  std::printf("%zu triangles, %zu queries; build %.2f ms\n", surface.triangles.size(),
              points.size(), 1e3 * build_seconds);
  std::printf("closest            %8.1f ns/query  (sum of distances %.9e)\n", 1e9 * plain / n,
              plain_sum);
  std::printf("closest from hint  %8.1f ns/query  (sum of distances %.9e)\n", 1e9 * hinted / n,
              hinted_sum);
  std::printf("closest_or_below   %8.1f ns/query  (sum of distances %.9e)\n", 1e9 * bounded / n,
              below_sum);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  double below = 1e-3;
  std::vector<std::string> paths;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--below") == 0 && i + 1 < argc) {
      below = std::atof(argv[++i]);
    } else {
      paths.emplace_back(argv[i]);
    }
  }
  if (paths.empty() || paths.size() > 2) {
    std::fprintf(stderr, "usage: bench_closest_point [--runs N] [--below REL] TARGET [QUERIES]\n");
    return 2;
  }
  return run(paths[0], paths.size() == 2 ? paths[1] : std::string(), runs, below);
}
