// bench_seeds: speed of thesis ch. 3 (matcher/voxelize, gabor_descriptors, seed_points).
// Targets (issue 4): descriptors of a 30k-vertex frame at the default resolution within 1 s
// on one core; a frame pair's seeds within 2 s on a 2-core machine. Reports wall time and
// process CPU time (the machine may be shared), best of `--repeat` runs.
//   bench_seeds [--repeat N]
#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>

#include "codec/mesh_io.h"
#include "matcher/preprocess.h"
#include "matcher/seed_points.h"

namespace {

using namespace mc::match;

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
  double wall = 1e300, cpu = 1e300;
};

Timing best_of(int repeat, const std::function<bool()>& fn) {
  Timing best;
  for (int i = 0; i < repeat; ++i) {
    const double c0 = cpu_seconds();
    const auto w0 = std::chrono::steady_clock::now();
    if (!fn()) std::exit(1);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    best.wall = std::min(best.wall, wall);
    best.cpu = std::min(best.cpu, cpu_seconds() - c0);
  }
  return best;
}

// The lumpy sphere of the seed tests (unit sphere plus smooth bumps), as a UV sphere.
Surface lumpy_sphere(int rings, int segments) {
  static const struct { Vec3 dir; double height, width; } kBumps[] = {
      {{1, 0, 0}, 0.35, 0.35},  {{0, 1, 0.3}, 0.25, 0.5},  {{-0.5, -0.5, 0.7}, 0.3, 0.25},
      {{0.2, -1, -0.4}, 0.2, 0.3}, {{-1, 0.4, -0.6}, 0.4, 0.45}, {{0.3, 0.6, -1}, 0.15, 0.2},
      {{0.7, 0.7, 0.7}, -0.15, 0.4}};
  Surface s;
  auto add = [&](double th, double ph) {
    const Vec3 n(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
    double r = 1.0;
    for (const auto& b : kBumps)
      r += b.height * std::exp(-(n - b.dir.normalized()).squaredNorm() / (b.width * b.width));
    s.positions.push_back(r * n);
  };
  add(0, 0);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) add(M_PI * i / rings, 2 * M_PI * j / segments);
  add(M_PI, 0);
  const uint32_t south = uint32_t(s.positions.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) s.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      s.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      s.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) s.triangles.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
  return s;
}

bool load(const std::string& path, Surface* out) {
  auto mesh = mc::read_mesh(path);
  if (!mesh.ok()) return false;
  auto clean = preprocess(mesh->positions, mesh->triangles);
  if (!clean.ok()) return false;
  *out = std::move(clean->surface);
  return true;
}

void bench_frame(const char* name, const Surface& s, int repeat) {
  mc::StatusOr<VoxelGrid> grid = mc::internal_error("not run");
  const Timing tv = best_of(repeat, [&] {
    grid = voxelize(s);
    return grid.ok();
  });
  size_t shell = grid->shell.size();
  const Timing td = best_of(repeat, [&] { return gabor_descriptors(*grid, {.threads = 1}).ok(); });
  std::printf("%-28s %6zu vertices  %6zu shell voxels  voxelize %.3f s (cpu %.3f)  "
              "descriptors 1 thread %.3f s (cpu %.3f)  total %.3f s\n",
              name, s.vertex_count(), shell, tv.wall, tv.cpu, td.wall, td.cpu, tv.wall + td.wall);
}

void bench_pair(const char* name, const Surface& a, const Surface& b, int repeat) {
  size_t seeds = 0;
  const Timing t = best_of(repeat, [&] {
    auto r = find_seeds(a, b, {});
    if (r.ok()) seeds = r->seeds.size();
    return r.ok();
  });
  std::printf("%-28s seeds %3zu  pair with 2 threads %.3f s wall (cpu %.3f)\n", name, seeds, t.wall, t.cpu);
}

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], "--repeat") == 0) repeat = std::max(1, std::atoi(argv[i + 1]));
  const Surface big = lumpy_sphere(122, 245);  // 29,282 vertices
  Surface moved = lumpy_sphere(130, 233);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.15, Vec3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
  for (Vec3& p : moved.positions) p = R * p + Vec3(0.06, -0.04, 0.03);
  bench_frame("lumpy sphere 30k", big, repeat);
  bench_pair("lumpy sphere 30k pair", big, moved, repeat);
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/";
  Surface h1, h2, t1, t2;
  if (load(dir + "horse-gallop/0001.obj", &h1) && load(dir + "horse-gallop/0002.obj", &h2)) {
    bench_frame("horse-gallop 0001", h1, repeat);
    bench_pair("horse-gallop 0001-0002", h1, h2, repeat);
  }
  if (load(dir + "tvmc-collision/mesh_0000.obj", &t1) && load(dir + "tvmc-collision/mesh_0001.obj", &t2)) {
    bench_frame("tvmc-collision 0000", t1, repeat);
    bench_pair("tvmc-collision 0000-0001", t1, t2, repeat);
  }
  return 0;
}
