// bench_patch_pair: one seed pair -> validated patch pair, from extraction to error (thesis
// ch. 4: §4.1 extraction and ICP, §4.2 parametrization, alignment and validation, §4.3
// error), per stage, on one core (thread CPU time, medians over seeds). Target (issue 5): one ~500-triangle patch pair in <= 20 ms.
// Also compares the parametrization methods on corpus patches (injective rate, distortion,
// time) and per method the pair outcome (valid rate, Laplacian vs fallback, error).
//
// Usage: bench_patch_pair [frame_a.obj frame_b.obj] [--seeds N] [--triangles T] [--quick]
//                         [--icp point_to_plane|symmetric] [--find-seeds]
//                         [--icp-region-steps K]
//   --find-seeds: seed pairs from Matcher I (find_seeds, first N) instead of the same
//   triangle index on both frames (which only pairs like points when the frames share
//   connectivity, as horse-gallop's do).
//   (default: ../shared/corpus/real/horse-gallop/0001.obj and 0002.obj, 40 seeds, 500;
//   --quick: only the default pipeline, no method comparison)
#include <algorithm>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "codec/mesh_io.h"
#include "matcher/patch_pair.h"
#include "matcher/preprocess.h"
#include "matcher/seed_points.h"

namespace {

using namespace mc::match;

// Thread CPU time: the shared machine's load does not inflate it.
double now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool load(const std::string& path, Surface& out) {
  auto mesh = mc::read_mesh(path);
  if (!mesh.ok()) return std::fprintf(stderr, "%s\n", mesh.status().to_string().c_str()), false;
  auto clean = preprocess(mesh->positions, mesh->triangles);
  if (!clean.ok()) return std::fprintf(stderr, "%s\n", clean.status().to_string().c_str()), false;
  out = std::move(clean->surface);
  return true;
}

using Seeds = std::vector<std::pair<SurfacePoint, SurfacePoint>>;

// n triangles spread over the source, each paired with the same index on the target.
Seeds seeds_of(const Surface& s, int n) {
  Seeds seeds;
  for (int k = 0; k < n; ++k) {
    const SurfacePoint p{uint32_t((uint64_t(k) * 7919u) % s.triangle_count()), 1.0 / 3, 1.0 / 3};
    seeds.emplace_back(p, p);
  }
  return seeds;
}

// The first n seed pairs of Matcher I.
Seeds found_seeds(const Surface& a, const Surface& b, int n) {
  Seeds seeds;
  auto found = find_seeds(a, b);
  if (!found.ok()) return std::fprintf(stderr, "%s\n", found.status().to_string().c_str()), seeds;
  for (const SeedPair& s : found->seeds)
    if (int(seeds.size()) < n) seeds.emplace_back(s.source.point, s.target.point);
  return seeds;
}

// Stage times of valid pairs (median over seeds).
void bench_pairs(const Surface& a, const Surface& b, const Seeds& seeds,
                 const PairOptions& o, const char* label) {
  const PatchContext ca = make_patch_context(a), cb = make_patch_context(b);
  std::vector<double> total, ex, icp, par, al, val, err, map, tris_s, tris_t, erel;
  int valid = 0, fallback = 0, regions = 0;
  std::map<std::string, int> reasons;
  for (const auto& [source_seed, target_seed] : seeds) {
    const double t0 = now_ms();
    auto pair = match_patch_pair(a, ca, source_seed, b, cb, target_seed, o);
    const double t1 = now_ms();
    if (!pair.ok()) {
      ++reasons["error: " + pair.status().to_string()];
      continue;
    }
    if (!pair->valid) {
      ++reasons[pair->reason.substr(0, pair->reason.find(" ("))];
      continue;
    }
    ++valid;
    if (pair->aligned.steps == 0) ++fallback;
    if (pair->icp_region_steps > 0) ++regions;
    const PairTimings& tm = pair->timings;
    total.push_back(t1 - t0), ex.push_back(tm.extract), icp.push_back(tm.icp);
    par.push_back(tm.parametrize), al.push_back(tm.align), val.push_back(tm.validate);
    err.push_back(tm.error), map.push_back(tm.map);
    tris_s.push_back(double(pair->source.mesh.triangle_count()));
    tris_t.push_back(double(pair->target.mesh.triangle_count()));
    erel.push_back(pair->error.e_tot_relative);
  }
  std::printf("%-24s valid %2d/%zu  fallback-align %2d  icp-regions %2d  median: total %6.2f ms | extract %5.2f "
              "icp %5.2f param %5.2f align %5.2f validate %5.2f error %5.2f map %5.2f | "
              "tris %4.0f/%4.0f  E_rel %.2e\n",
              label, valid, seeds.size(), fallback, regions, median(total), median(ex), median(icp),
              median(par), median(al), median(val), median(err), median(map), median(tris_s),
              median(tris_t), median(erel));
  for (const auto& [reason, count] : reasons) std::printf("    invalid %2d: %s\n", count, reason.c_str());
}

// Parametrization methods on the source patches alone (no fallback).
void bench_methods(const Surface& a, const Seeds& seeds, double area) {
  const PatchContext ca = make_patch_context(a);
  PatchOptions po;
  po.area = area;
  std::vector<Patch> patches;
  for (const auto& seed : seeds) {
    auto p = extract_patch(a, ca, seed.first, po);
    if (p.ok() && p->valid()) patches.push_back(std::move(p).value());
  }
  std::printf("\nparametrization on %zu disk patches (no fallback):\n", patches.size());
  std::printf("%-24s %9s %10s %10s %9s\n", "method", "injective", "angle", "area", "ms");
  for (ParamMethod m : kAllParamMethods) {
    int ok = 0;
    std::vector<double> angle, areas, ms;
    for (const Patch& p : patches) {
      const double t0 = now_ms();
      auto r = parameterize(p.mesh, {m, m});
      ms.push_back(now_ms() - t0);
      if (!r.ok()) continue;
      ++ok;
      const Distortion d = param_distortion(p.mesh, r->uv);
      angle.push_back(d.angle), areas.push_back(d.area);
    }
    std::printf("%-24s %4d/%-4zu %10.3f %10.3f %9.3f\n", std::string(param_method_name(m)).c_str(),
                ok, patches.size(), median(angle), median(areas), median(ms));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string fa = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/0001.obj";
  std::string fb = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/0002.obj";
  int n = 40;
  double triangles = 500;
  std::vector<std::string> files;
  bool quick = false, find = false;
  int region_steps = PairOptions().icp_region_steps;
  IcpObjective objective = PairOptions().icp.objective;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      quick = true;
    } else if (!std::strcmp(argv[i], "--icp-region-steps") && i + 1 < argc) {
      region_steps = std::max(0, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--find-seeds")) {
      find = true;
    } else if (!std::strcmp(argv[i], "--icp") && i + 1 < argc) {
      const std::string name = argv[++i];
      if (name == "point_to_plane") {
        objective = IcpObjective::kPointToPlane;
      } else if (name == "symmetric") {
        objective = IcpObjective::kSymmetric;
      } else {
        return std::fprintf(stderr, "unknown --icp %s\n", name.c_str()), 1;
      }
    } else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      n = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--triangles") && i + 1 < argc) {
      triangles = std::max(10.0, std::atof(argv[++i]));
    } else {
      files.push_back(argv[i]);
    }
  }
  if (files.size() == 2) fa = files[0], fb = files[1];
  Surface a, b;
  if (!load(fa, a) || !load(fb, b)) return 2;
  const Seeds seeds = find ? found_seeds(a, b, n) : seeds_of(a, n);
  PairOptions o;
  o.icp.objective = objective;
  o.icp_region_steps = region_steps;
  o.patch.area = triangles * a.area() / double(a.triangle_count());
  std::printf("%s -> %s: %zu / %zu triangles, source patch area for ~%.0f triangles\n",
              fa.c_str(), fb.c_str(), a.triangle_count(), b.triangle_count(), triangles);
  bench_pairs(a, b, seeds, o, "pair (mean_value)");
  if (quick) return 0;
  for (ParamMethod m : {ParamMethod::kTutte, ParamMethod::kSymmetricMeanValue,
                        ParamMethod::kCgalDiscreteAuthalic, ParamMethod::kCgalLscm,
                        ParamMethod::kCgalArap}) {
    o.param = {m, ParamMethod::kMeanValue};
    bench_pairs(a, b, seeds, o, (std::string("pair (") + std::string(param_method_name(m)) + ")").c_str());
  }
  bench_methods(a, seeds, o.patch.area);
  return 0;
}
