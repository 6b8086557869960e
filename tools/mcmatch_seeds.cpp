// `mcmatch seeds`: two meshes -> seed point pairs (thesis ch. 3: §3.1 voxelization, §3.2
// Gabor descriptors, §3.3 seeds) as JSON, and optionally a GLB showing both meshes, the seed
// pairs as lines and, on the target, the descriptor distance E (eq. 3.17) from one source
// voxel to every target vertex, green (alike) to red (unlike), like the thesis's Figs. 3.3-3.5.
#include "tools/mcmatch_seeds.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "matcher/preprocess.h"
#include "matcher/seed_points.h"
#include "tools/mcmatch_common.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

using namespace mc::match;

nlohmann::json vec(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

nlohmann::json to_json(const SeedResult& r) {
  nlohmann::json seeds = nlohmann::json::array();
  for (const SeedPair& p : r.seeds)
    seeds.push_back({{"source", vec(p.source.position)},
                     {"target", vec(p.target.position)},
                     {"distance", p.distance},
                     {"curvature", p.source_curvature},
                     {"target_curvature", p.target_curvature},
                     {"source_triangle", p.source.point.triangle},
                     {"source_uv", {p.source.point.u, p.source.point.v}},
                     {"target_triangle", p.target.point.triangle},
                     {"target_uv", {p.target.point.u, p.target.point.v}},
                     {"source_vertex", p.source.vertex},
                     {"target_vertex", p.target.vertex},
                     {"region", p.region}});
  return {{"seeds", seeds},
          {"voxel_size", r.source_grid.voxel_size},
          {"curvature_unit", r.curvature_unit},
          {"source_shell_voxels", r.source_grid.shell.size()},
          {"target_shell_voxels", r.target_grid.shell.size()}};
}

Mesh to_mesh(const Surface& s) {
  Mesh m;
  for (const Vec3& p : s.positions) m.positions.push_back({float(p.x()), float(p.y()), float(p.z())});
  m.triangles.assign(s.triangles.begin(), s.triangles.end());
  return m;
}

// Shell index of the shell voxel nearest to p among the voxel holding p and its neighbours.
std::optional<size_t> shell_near(const VoxelGrid& g, const Vec3& p) {
  std::array<int, 3> c{};
  if (!g.locate(p, &c)) return std::nullopt;
  std::optional<size_t> best;
  double bd = 0.0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = c[0] + dx, y = c[1] + dy, z = c[2] + dz;
        if (x < 0 || y < 0 || z < 0 || x >= g.dims[0] || y >= g.dims[1] || z >= g.dims[2]) continue;
        const uint32_t v = uint32_t(g.index(x, y, z));
        const auto it = std::lower_bound(g.shell.begin(), g.shell.end(), v);
        if (it == g.shell.end() || *it != v) continue;
        const double d = (g.center(v) - p).squaredNorm();
        if (!best || d < bd) {
          best = size_t(it - g.shell.begin());
          bd = d;
        }
      }
  return best;
}

// Green (E = 0) to red (E >= the 90th percentile); grey where a vertex has no shell voxel.
std::vector<std::array<float, 4>> distance_colours(const SeedResult& r, const Surface& target,
                                                   size_t probe) {
  std::vector<double> e(target.vertex_count(), -1.0);
  for (size_t v = 0; v < target.vertex_count(); ++v)
    if (const auto j = shell_near(r.target_grid, target.positions[v]))
      e[v] = descriptor_distance(r.source_descriptors.of(probe), r.target_descriptors.of(*j));
  std::vector<double> known;
  for (double x : e)
    if (x >= 0) known.push_back(x);
  double top = 1.0;
  if (!known.empty()) {
    std::nth_element(known.begin(), known.begin() + long(known.size() * 9 / 10), known.end());
    top = std::max(1e-12, known[known.size() * 9 / 10]);
  }
  std::vector<std::array<float, 4>> c(target.vertex_count());
  for (size_t v = 0; v < c.size(); ++v) {
    if (e[v] < 0) {
      c[v] = {0.5f, 0.5f, 0.5f, 1.0f};
      continue;
    }
    const float t = float(std::min(1.0, e[v] / top));
    c[v] = {t, 1.0f - t, 0.1f, 1.0f};
  }
  return c;
}

// Source: grey, turquoise within the probe voxel's descriptor window, magenta at the probe.
std::vector<std::array<float, 4>> probe_colours(const SeedResult& r, const Surface& source,
                                                size_t probe, double window) {
  const Vec3 centre = r.source_grid.center(r.source_grid.shell[probe]);
  std::vector<std::array<float, 4>> c(source.vertex_count(), {0.7f, 0.7f, 0.7f, 1.0f});
  for (size_t v = 0; v < c.size(); ++v) {
    const double d = (source.positions[v] - centre).norm();
    if (d <= window) c[v] = {0.1f, 0.8f, 0.8f, 1.0f};
    if (d <= r.source_grid.voxel_size) c[v] = {0.9f, 0.1f, 0.9f, 1.0f};
  }
  return c;
}

Status write_scene(const std::string& path, const SeedResult& r, const Surface& source,
                   const Surface& target, int probe_seed) {
  size_t probe = 0;  // the shell index of the probe voxel
  if (!r.seeds.empty()) {
    const size_t i = size_t(std::clamp(probe_seed, 0, int(r.seeds.size()) - 1));
    probe = size_t(std::lower_bound(r.source_grid.shell.begin(), r.source_grid.shell.end(),
                                    r.seeds[i].source_voxel) -
                   r.source_grid.shell.begin());
  }
  if (r.source_grid.shell.empty()) return bad_input("the source has no shell voxels");
  const Mesh sm = to_mesh(source), tm = to_mesh(target);
  const auto [lo, hi] = used_bounds(source);
  const float shift = float(1.2 * (hi - lo).x() + 4 * r.source_grid.voxel_size);
  std::vector<SceneMesh> meshes(2);
  meshes[0] = {&sm, probe_colours(r, source, probe, 5.5 * r.source_grid.voxel_size), {0, 0, 0},
               "source"};
  meshes[1] = {&tm, distance_colours(r, target, probe), {shift, 0, 0}, "target"};
  SceneLines lines;
  lines.name = "seed pairs";
  lines.color = {1.0f, 0.9f, 0.0f, 1.0f};
  for (const SeedPair& p : r.seeds) {
    const Vec3& a = p.source.position;
    const Vec3& b = p.target.position;
    lines.segments.push_back({Vec3f{float(a.x()), float(a.y()), float(a.z())},
                              Vec3f{float(b.x()) + shift, float(b.y()), float(b.z())}});
  }
  return write_glb_scene(path, meshes, std::span<const SceneLines>(&lines, 1));
}

Status run(const SeedsArgs& args) {
  MC_ASSIGN_OR_RETURN(Surface source, load_surface(args.source));
  MC_ASSIGN_OR_RETURN(Surface target, load_surface(args.target));
  SeedOptions o;
  o.voxelize.coarse_cells = args.voxels;
  o.regions = args.regions;
  o.min_curvature = args.min_curvature;
  o.threads = args.threads;
  MC_ASSIGN_OR_RETURN(SeedResult r, find_seeds(source, target, o));
  const std::string text = to_json(r).dump(2) + "\n";
  if (args.json.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    MC_RETURN_IF_ERROR(fmt::write_file_atomic(
        args.json, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size())));
  }
  if (!args.glb.empty()) MC_RETURN_IF_ERROR(write_scene(args.glb, r, source, target, args.probe_seed));
  return Status::ok_status();
}

}  // namespace

int run_seeds(const SeedsArgs& args) {
  Status s;
  try {
    s = run(args);
  } catch (const std::bad_alloc&) {
    s = limit_exceeded("out of memory");
  } catch (const std::exception& e) {
    s = internal_error(e.what());
  }
  return s.ok() ? 0 : report_failure("mcmatch seeds", s);
}

CLI::App* add_seeds_command(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<SeedsArgs>();
  CLI::App* cmd = app.add_subcommand("seeds", "Seed point pairs: voxels, Gabor descriptors, curvature");
  cmd->add_option("SRC", args->source, "Source mesh")->required();
  cmd->add_option("TGT", args->target, "Target mesh")->required();
  cmd->add_option("--json", args->json, "Write the seeds as JSON here (default: stdout)");
  cmd->add_option("--out", args->glb, "Write both meshes, the seed pairs and E as colours (GLB)");
  cmd->add_option("--voxels", args->voxels, "Coarse voxels across the longest side")
      ->check(CLI::Range(8, 512));
  cmd->add_option("--regions", args->regions, "Local regions per axis")->check(CLI::Range(1, 16));
  cmd->add_option("--min-curvature", args->min_curvature, "K_min on K times the box diagonal squared")
      ->check(CLI::Range(0.0, 1e12));
  cmd->add_option("--probe-seed", args->probe_seed, "Seed whose source voxel colours the target")
      ->check(CLI::Range(0, 1 << 20));
  cmd->add_option("--threads", args->threads, "1: one thread; 2: source and target in parallel")
      ->check(CLI::Range(1, 64));
  cmd->callback([args, exit_code] { *exit_code = run_seeds(*args); });
  return cmd;
}

}  // namespace mc::tools
