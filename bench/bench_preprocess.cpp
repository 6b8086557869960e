// bench_preprocess: speed of the matcher's front end - preprocess (thesis ch. 2: weld,
// degenerate/duplicate triangles, components, manifold checks), patch extraction (§4.1) and
// ICP from a seed pair (§4.1, Algorithm 3, eq. 4.2). Prints milliseconds, best of N runs, on
// one core (thread CPU time). Targets: a 30k-vertex frame preprocessed in a few ms; one ~500-triangle patch
// pair extracted and aligned well inside the 20 ms budget for the whole pair stage.
//
// Usage: bench_preprocess [corpus_dir...]   (default: ../shared/corpus/real/*)
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "codec/mesh_io.h"
#include "matcher/icp.h"
#include "matcher/patch_extract.h"
#include "matcher/preprocess.h"

namespace {

namespace fs = std::filesystem;
using mc::match::Tri;
using P3 = std::array<float, 3>;

// CPU time of this thread in ms: the machine may be shared, and the target is "on one core".
double thread_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

template <typename F>
double best_ms(int runs, F&& f) {
  double best = 1e300;
  for (int r = 0; r < runs; ++r) {
    const double t = thread_ms();
    f();
    best = std::min(best, thread_ms() - t);
  }
  return best;
}

// A lumpy uv sphere: rings x segments quads, (rings - 1) * segments + 2 vertices.
void lumpy_sphere(int rings, int segments, std::vector<P3>& pos, std::vector<Tri>& tris) {
  auto add = [&](double th, double ph) {
    const double x = std::sin(th) * std::cos(ph), y = std::sin(th) * std::sin(ph),
                 z = std::cos(th);
    const double r = 1.0 + 0.15 * std::sin(3 * x + 1) * std::cos(2 * y) + 0.1 * std::sin(4 * z);
    pos.push_back({float(r * x), float(r * y), float(r * z)});
  };
  add(0, 0);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) add(M_PI * i / rings, 2 * M_PI * j / segments);
  add(M_PI, 0);
  const uint32_t south = uint32_t(pos.size() - 1);
  auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
  for (int j = 0; j < segments; ++j) tris.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i + 1 < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      tris.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
      tris.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
    }
  for (int j = 0; j < segments; ++j) tris.push_back({south, ring(rings - 1, j + 1), ring(rings - 1, j)});
}

void bench_frame(const char* name, const std::vector<P3>& pos, const std::vector<Tri>& tris) {
  mc::match::PreprocessResult last;
  const double ms = best_ms(20, [&] {
    auto r = mc::match::preprocess(pos, tris);
    if (r.ok()) last = std::move(r).value();
  });
  std::printf("preprocess %-28s %7zu v %7zu t: %7.2f ms  (%zu components, welded %llu)\n", name,
              pos.size(), tris.size(), ms, last.components.size(),
              (unsigned long long)last.welded_vertices);
}

// Unwelded copy: every triangle gets its own three vertices.
void soup(const std::vector<P3>& pos, const std::vector<Tri>& tris, std::vector<P3>& out_pos,
          std::vector<Tri>& out_tris) {
  for (const Tri& t : tris) {
    const uint32_t n = uint32_t(out_pos.size());
    for (uint32_t v : t) out_pos.push_back(pos[v]);
    out_tris.push_back({n, n + 1, n + 2});
  }
}

void bench_pair() {
  std::vector<P3> pa, pb;
  std::vector<Tri> ta, tb;
  lumpy_sphere(40, 80, pa, ta);
  lumpy_sphere(33, 70, pb, tb);
  const mc::match::Surface src = mc::match::surface_from_arrays(pa, ta);
  mc::match::Surface tgt = mc::match::surface_from_arrays(pb, tb);
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(1.0, mc::match::Vec3(1, 2, 3).normalized()).toRotationMatrix();
  for (auto& p : tgt.positions) p = rot * p + mc::match::Vec3(0.3, -0.2, 0.5);
  const auto sc = mc::match::make_patch_context(src), tc = mc::match::make_patch_context(tgt);
  const mc::match::PatchOptions opt{.area = 1.0};
  double extract_ms = 0, icp_ms = 0, tris_s = 0, tris_t = 0;
  int iterations = 0, iterations_sum = 0;
  int pairs = 0;
  for (uint32_t i = 0; i < 20; ++i) {
    const mc::match::SurfacePoint seed{(i * 317 + 50) % uint32_t(src.triangle_count()), 0.3, 0.3};
    const mc::match::Vec3 want = rot * src.point(seed) + mc::match::Vec3(0.3, -0.2, 0.5);
    mc::match::SurfacePoint tseed{0, 1.0 / 3, 1.0 / 3};
    double best = 1e300;
    for (uint32_t t = 0; t < tgt.triangle_count(); ++t) {
      const double d = (tgt.point({t, 1.0 / 3, 1.0 / 3}) - want).squaredNorm();
      if (d < best) best = d, tseed.triangle = t;
    }
    mc::match::Patch sp, tp;
    extract_ms += best_ms(5, [&] {
      sp = *mc::match::extract_patch(src, sc, seed, opt);
      tp = *mc::match::extract_patch(tgt, tc, tseed, mc::match::target_options(opt));
    });
    if (!sp.valid() || !tp.valid()) continue;
    icp_ms += best_ms(5, [&] {
      auto r = mc::match::icp_from_seeds(sp, tp);
      if (r.ok()) iterations = r->iterations;
    });
    iterations_sum += iterations;
    tris_s += double(sp.mesh.triangle_count());
    tris_t += double(tp.mesh.triangle_count());
    ++pairs;
  }
  std::printf("patch pair (%d pairs, %.0f / %.0f triangles): extract both %.2f ms, icp_from_seeds "
              "%.2f ms per pair (%.1f refinement iterations)\n",
              pairs, tris_s / pairs, tris_t / pairs, extract_ms / 20, icp_ms / pairs,
              double(iterations_sum) / pairs);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> dirs;
  for (int i = 1; i < argc; ++i) dirs.emplace_back(argv[i]);
  if (dirs.empty())
    for (const char* d : {"tvmc-collision", "horse-gallop"})
      dirs.push_back(fs::path(MC_SHARED_DIR) / "corpus" / "real" / d);
  for (const fs::path& dir : dirs) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".obj") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) continue;
    auto mesh = mc::read_mesh(files.front().string());
    if (!mesh.ok()) {
      std::printf("%s: %s\n", files.front().string().c_str(), mesh.status().to_string().c_str());
      continue;
    }
    const std::string name = dir.filename().string() + "/" + files.front().filename().string();
    bench_frame(name.c_str(), mesh->positions, mesh->triangles);
  }
  std::vector<P3> pos, soup_pos;
  std::vector<Tri> tris, soup_tris;
  lumpy_sphere(122, 246, pos, tris);  // about 30k vertices
  bench_frame("lumpy sphere", pos, tris);
  soup(pos, tris, soup_pos, soup_tris);
  bench_frame("lumpy sphere, unwelded", soup_pos, soup_tris);
  bench_pair();
  return 0;
}
