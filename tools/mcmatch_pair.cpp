// `mcmatch pair`: one seed pair -> validated patch pair (thesis ch. 4) as JSON and GLB.
// Flags become a match_patch_pair call; the seed is a source vertex, its partner the nearest
// target vertex unless --target-seed names one.
#include "tools/mcmatch_pair.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "codec/mesh_io.h"
#include "matcher/patch_pair.h"
#include "matcher/preprocess.h"
#include "tools/mcmatch_common.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

using namespace mc::match;

// The surface point at vertex v (its first incident triangle, corner weight 1).
StatusOr<SurfacePoint> vertex_point(const Surface& s, uint32_t v) {
  for (uint32_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k)
      if (s.triangles[t][size_t(k)] == v) return SurfacePoint{t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
  return invalid_argument("seed vertex " + std::to_string(v) + " is not on a triangle");
}

uint32_t nearest_vertex(const Surface& s, const Vec3& p) {
  uint32_t best = 0;
  for (uint32_t v = 1; v < s.vertex_count(); ++v)
    if ((s.positions[v] - p).squaredNorm() < (s.positions[best] - p).squaredNorm()) best = v;
  return best;
}

nlohmann::json to_json(const PatchPair& pair) {
  nlohmann::json j;
  j["valid"] = pair.valid;
  j["reason"] = pair.reason;
  j["attempts"] = pair.attempts;
  j["source"] = {{"triangles", pair.source.mesh.triangle_count()}, {"area", pair.source.area}};
  j["target"] = {{"triangles", pair.target.mesh.triangle_count()},
                 {"area", pair.target.mesh.area()},
                 {"trimmed_triangles", pair.trimmed_target_triangles}};
  const RigidTransform& x = pair.icp.transform;
  std::vector<double> r;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r.push_back(x.rotation(i, k));
  j["rotation"] = r;  // row-major; p_target ≈ rotation · p_source + translation
  j["translation"] = {x.translation.x(), x.translation.y(), x.translation.z()};
  j["icp"] = {{"rms", pair.icp.rms}, {"iterations", pair.icp.iterations},
              {"converged", pair.icp.converged}};
  j["parametrization"] = {{"source", param_method_name(pair.source_param.method)},
                          {"target", param_method_name(pair.target_param.method)},
                          {"align_steps", pair.aligned.steps}};
  const PatchError& e = pair.error;
  j["error"] = {{"e_source", e.e_source},           {"e_target", e.e_target},
                {"e_tot", e.e_tot},                 {"e_tot_normalized", e.e_tot_normalized},
                {"e_tot_relative_diag2", e.e_tot_relative}, {"area_source", e.area_source},
                {"area_target", e.area_target},     {"source_coverage", e.source_coverage},
                {"pieces", e.pieces}};
  const PairTimings& t = pair.timings;
  j["cpu_ms"] = {{"extract", t.extract}, {"icp", t.icp},     {"parametrize", t.parametrize},
                     {"align", t.align},     {"validate", t.validate}, {"error", t.error},
                     {"map", t.map},         {"total", t.total()}};
  return j;
}

Mesh to_mesh(const Surface& s) {
  Mesh m;
  for (const Vec3& p : s.positions) m.positions.push_back({float(p.x()), float(p.y()), float(p.z())});
  m.triangles.assign(s.triangles.begin(), s.triangles.end());
  return m;
}

Mesh uv_mesh(const Surface& s, const std::vector<Vec2>& uv) {
  Mesh m;
  for (const Vec2& p : uv) m.positions.push_back({float(p.x()), float(p.y()), 0.0f});
  m.triangles.assign(s.triangles.begin(), s.triangles.end());
  return m;
}

// Both patches in the target frame, and beside them the aligned source and the target
// parametrizations (the Figure 4.1 view).
Status write_scene(const std::string& path, const PatchPair& pair) {
  const Mesh src = to_mesh(pair.source_aligned), tgt = to_mesh(pair.target.mesh);
  Mesh src_uv, tgt_uv;
  if (!pair.aligned.uv.empty()) src_uv = uv_mesh(pair.source_aligned, pair.aligned.uv);
  if (!pair.target_param.uv.empty()) tgt_uv = uv_mesh(pair.target.mesh, pair.target_param.uv);
  const float shift = float(2.0 * pair.error.diagonal + 1.0);
  std::vector<SceneMesh> scene = {{&src, {}, {0, 0, 0}, "source_patch_aligned"},
                                  {&tgt, {}, {0, 0, 0}, "target_patch"}};
  if (!src_uv.empty()) scene.push_back({&src_uv, {}, {shift, 0, 0.001f}, "source_uv_aligned"});
  if (!tgt_uv.empty()) scene.push_back({&tgt_uv, {}, {shift, 0, 0}, "target_uv"});
  return write_glb_scene(path, scene);
}

Status run(const PairArgs& args) {
  MC_ASSIGN_OR_RETURN(Surface src, load_surface(args.source));
  MC_ASSIGN_OR_RETURN(Surface tgt, load_surface(args.target));
  if (args.seed >= src.vertex_count()) return invalid_argument("--seed is past the source vertices");
  if (args.target_seed >= int64_t(tgt.vertex_count()))
    return invalid_argument("--target-seed is past the target vertices");
  const uint32_t tseed = args.target_seed >= 0 ? uint32_t(args.target_seed)
                                               : nearest_vertex(tgt, src.positions[args.seed]);
  MC_ASSIGN_OR_RETURN(SurfacePoint sp, vertex_point(src, args.seed));
  MC_ASSIGN_OR_RETURN(SurfacePoint tp, vertex_point(tgt, tseed));
  PairOptions o;
  o.patch.area = args.triangles * src.area() / double(src.triangle_count());
  o.build_map = false;
  const PatchContext cs = make_patch_context(src), ct = make_patch_context(tgt);
  MC_ASSIGN_OR_RETURN(PatchPair pair, match_patch_pair(src, cs, sp, tgt, ct, tp, o));
  nlohmann::json j = to_json(pair);
  j["seed"] = {{"source_vertex", args.seed}, {"target_vertex", tseed}};
  if (!args.json.empty()) {
    std::ofstream out(args.json);
    out << j.dump(2) << "\n";
    if (!out) return io_error(args.json + ": cannot write");
  } else {
    std::printf("%s\n", j.dump(2).c_str());
  }
  if (!args.glb.empty()) MC_RETURN_IF_ERROR(write_scene(args.glb, pair));
  return Status::ok_status();
}

}  // namespace

int run_pair(const PairArgs& args) {
  const Status s = run(args);
  return s.ok() ? 0 : report_failure("mcmatch pair", s);
}

CLI::App* add_pair_command(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<PairArgs>();
  CLI::App* cmd = app.add_subcommand("pair", "Match one seed pair: patches, ICP, map and error");
  cmd->add_option("SRC", args->source, "Source mesh")->required();
  cmd->add_option("TGT", args->target, "Target mesh")->required();
  cmd->add_option("--seed", args->seed, "Source seed vertex");
  cmd->add_option("--target-seed", args->target_seed,
                  "Target seed vertex (default: nearest to the source seed)");
  cmd->add_option("--triangles", args->triangles, "Source patch size in mean triangles")
      ->check(CLI::Range(10.0, 1e6));
  cmd->add_option("--json", args->json, "Write the result as JSON here (default: stdout)");
  cmd->add_option("--out", args->glb, "Write both patches and parametrizations as GLB");
  cmd->callback([args, exit_code] { *exit_code = run_pair(*args); });
  return cmd;
}

}  // namespace mc::tools
