// bench_match: global matching of consecutive frame pairs (thesis ch. 5, Algorithm 4; ch. 6
// Table 6.1 columns), wall time per pair on the given thread count, matched area and error.
// Speed targets (issue 6): a 30k-vertex frame pair in <= 5 s on 2 cores (kDescriptors); the
// codec's kIdentity path in about 1.5 s.
//
// Usage: bench_match FRAME... [--seeding identity|descriptors] [--threads N] [--threshold E]
//                    [--max-patch-triangles T] [--icp-iterations N] [--icp-convergence C]
//                    [--icp-region-steps N] [--fractions F,F,...] [--spacing S] [--rounds N]
//                    [--neighbour-weight W] [--radius-factor R] [--idle-passes N]
//                    [--grow-steps N] [--failed-spacing F] [--pairs N]
//   FRAME...: two or more mesh files; each consecutive pair is matched. Default: the first two
//   frames of ../shared/corpus/real/tvmc-collision.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "codec/mesh_io.h"
#include "matcher/global_match.h"
#include "matcher/preprocess.h"

namespace {

using namespace mc::match;

bool load(const std::string& path, Surface& out) {
  auto mesh = mc::read_mesh(path);
  if (!mesh.ok()) return std::fprintf(stderr, "%s\n", mesh.status().to_string().c_str()), false;
  auto clean = preprocess(mesh->positions, mesh->triangles);
  if (!clean.ok()) return std::fprintf(stderr, "%s\n", clean.status().to_string().c_str()), false;
  out = std::move(clean->surface);
  return true;
}

int usage() {
  std::fprintf(stderr,
               "usage: bench_match FRAME... [--seeding identity|descriptors] [--threads N] "
               "[--threshold E] [--max-patch-triangles T] [--icp-iterations N] [--icp-convergence C] "
               "[--icp-region-steps N] [--fractions F,F,...] [--spacing S] [--rounds N] [--neighbour-weight W] [--radius-factor R] [--idle-passes N] [--grow-steps N] [--failed-spacing F] [--pairs N]\n");
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> frames;
  MatchOptions o;
  o.seeding = Seeding::kIdentity;
  o.threads = 2;
  size_t max_pairs = SIZE_MAX;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--seeding" && has_value) {
      const std::string v = argv[++i];
      if (v == "identity") o.seeding = Seeding::kIdentity;
      else if (v == "descriptors") o.seeding = Seeding::kDescriptors;
      else return usage();
    } else if (a == "--threads" && has_value) {
      o.threads = std::atoi(argv[++i]);
    } else if (a == "--threshold" && has_value) {
      o.max_error_rel = std::atof(argv[++i]);
    } else if (a == "--max-patch-triangles" && has_value) {
      o.max_patch_triangles = std::atof(argv[++i]);
    } else if (a == "--icp-iterations" && has_value) {
      o.pair.icp.max_iterations = std::atoi(argv[++i]);
    } else if (a == "--icp-convergence" && has_value) {
      o.pair.icp.convergence = std::atof(argv[++i]);
    } else if (a == "--icp-region-steps" && has_value) {
      o.pair.icp_region_steps = std::atoi(argv[++i]);
    } else if (a == "--fractions" && has_value) {
      o.patch_area_fractions.clear();
      for (const char* p = argv[++i]; *p;) {
        char* end = nullptr;
        o.patch_area_fractions.push_back(std::strtod(p, &end));
        if (end == p) return usage();
        p = *end == ',' ? end + 1 : end;
      }
    } else if (a == "--spacing" && has_value) {
      o.seed_spacing = std::atof(argv[++i]);
    } else if (a == "--neighbour-weight" && has_value) {
      o.neighbour_weight = std::atof(argv[++i]);
    } else if (a == "--radius-factor" && has_value) {
      o.radius_factor = std::atof(argv[++i]);
    } else if (a == "--idle-passes" && has_value) {
      o.idle_passes = std::atoi(argv[++i]);
    } else if (a == "--grow-steps" && has_value) {
      o.grow_steps = std::atoi(argv[++i]);
    } else if (a == "--failed-spacing" && has_value) {
      o.failed_spacing = std::atof(argv[++i]);
    } else if (a == "--rounds" && has_value) {
      o.max_rounds = std::atoi(argv[++i]);
    } else if (a == "--pairs" && has_value) {
      max_pairs = size_t(std::atoll(argv[++i]));
    } else if (a.rfind("--", 0) == 0) {
      return usage();
    } else {
      frames.push_back(a);
    }
  }
  if (frames.empty()) {
    const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
    frames = {dir + "mesh_0000.obj", dir + "mesh_0001.obj"};
  }
  if (frames.size() < 2) return usage();
  std::printf("seeding %s, threads %d, threshold %.3g, max patch triangles %.0f\n",
              o.seeding == Seeding::kIdentity ? "identity" : "descriptors", o.threads,
              o.max_error_rel, o.max_patch_triangles);
  std::printf("%-6s %8s %8s %7s %7s %10s %8s %8s %9s\n", "pair", "verts_s", "verts_t", "src%",
              "tgt%", "err/area", "patches", "cands", "wall_ms");
  Surface a, b;
  if (!load(frames[0], a)) return 2;
  double sum_s = 0, sum_t = 0, sum_e = 0, sum_ms = 0;
  size_t n = 0;
  for (size_t k = 1; k < frames.size() && n < max_pairs; ++k, ++n) {
    if (!load(frames[k], b)) return 2;
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = match_meshes(a, b, o);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!r.ok()) return std::fprintf(stderr, "%s\n", r.status().to_string().c_str()), 4;
    std::printf("%zu&%-4zu %8zu %8zu %7.2f %7.2f %10.3g %8zu %8llu %9.0f\n", k - 1, k, a.vertex_count(),
                b.vertex_count(), 100 * r->source_area_fraction, 100 * r->target_area_fraction,
                r->error_per_area_rel, r->patches.size(), (unsigned long long)r->candidates, ms);
    sum_s += r->source_area_fraction, sum_t += r->target_area_fraction;
    sum_e += r->error_per_area_rel, sum_ms += ms;
    std::printf("       candidates: %llu valid, %llu over threshold, %llu failed sync, %llu overlapping\n",
                (unsigned long long)r->valid_candidates, (unsigned long long)r->over_threshold,
                (unsigned long long)r->sync_failed, (unsigned long long)r->overlapping);
    const PairTimings& t = r->pair_timings;
    std::printf("       cpu ms: extract %.0f, icp %.0f, parametrize %.0f, align %.0f, validate %.0f, "
                "error %.0f, sync %.0f\n", t.extract, t.icp, t.parametrize, t.align, t.validate, t.error,
                r->sync_ms);
    for (const auto& [why, count] : r->invalid_reasons) std::printf("       invalid: %s %llu\n", why.c_str(), (unsigned long long)count);
    a = std::move(b);
  }
  std::printf("%-6s %8s %8s %7.2f %7.2f %10.3g %8s %8s %9.0f\n", "mean", "", "", 100 * sum_s / double(n),
              100 * sum_t / double(n), sum_e / double(n), "", "", sum_ms / double(n));
  return 0;
}
