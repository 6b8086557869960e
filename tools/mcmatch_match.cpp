// `mcmatch SRC TGT`: global matching of two meshes (thesis ch. 5) as JSON and GLB. Flags
// become one match_meshes call (matcher/global_match.h).
#include "tools/mcmatch_match.h"

#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "tools/mcmatch_common.h"
#include "tools/tool_common.h"

namespace mc::tools {
namespace {

using namespace mc::match;

struct MatchArgs {
  std::string source, target, json, glb;
  MatchFlags flags;
};

// A distinct, saturated colour per patch (golden-angle hue steps).
std::array<float, 4> patch_colour(size_t i) {
  const double h = std::fmod(double(i) * 0.618033988749895, 1.0) * 6.0;
  const double x = 1.0 - std::fabs(std::fmod(h, 2.0) - 1.0);
  const int sector = int(h);
  std::array<double, 3> rgb{};
  switch (sector) {
    case 0: rgb = {1, x, 0}; break;
    case 1: rgb = {x, 1, 0}; break;
    case 2: rgb = {0, 1, x}; break;
    case 3: rgb = {0, x, 1}; break;
    case 4: rgb = {x, 0, 1}; break;
    default: rgb = {1, 0, x}; break;
  }
  return {float(0.15 + 0.85 * rgb[0]), float(0.15 + 0.85 * rgb[1]), float(0.15 + 0.85 * rgb[2]), 1.0f};
}

// The given parent triangles of `s` as a mesh of their own (vertices renumbered).
Mesh sub_mesh(const Surface& s, std::span<const uint32_t> triangles) {
  Mesh m;
  std::unordered_map<uint32_t, uint32_t> local;
  for (uint32_t t : triangles) {
    Tri out{};
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = s.triangles[t][size_t(k)];
      auto [it, added] = local.emplace(v, uint32_t(m.positions.size()));
      if (added) {
        const Vec3& p = s.positions[v];
        m.positions.push_back({float(p.x()), float(p.y()), float(p.z())});
      }
      out[size_t(k)] = it->second;
    }
    m.triangles.push_back(out);
  }
  return m;
}

// One mesh per matched patch on each side, plus the unmatched rest in grey; the target is
// shifted along x by 1.2 bounding-box widths so the two stand side by side.
Status write_scene(const std::string& path, const Surface& src, const Surface& tgt, const MatchResult& r) {
  std::vector<Mesh> meshes;
  std::vector<std::array<float, 4>> colours;
  std::vector<std::string> names;
  std::vector<int> side;
  std::vector<uint8_t> src_used(src.triangle_count(), 0), tgt_used(tgt.triangle_count(), 0);
  for (size_t i = 0; i < r.patches.size(); ++i) {
    const MatchedPatch& p = r.patches[i];
    meshes.push_back(sub_mesh(src, p.source_triangles));
    colours.push_back(patch_colour(i)), names.push_back("source_patch_" + std::to_string(i)), side.push_back(0);
    meshes.push_back(sub_mesh(tgt, p.target_triangles));
    colours.push_back(patch_colour(i)), names.push_back("target_patch_" + std::to_string(i)), side.push_back(1);
    for (uint32_t t : p.source_triangles) src_used[t] = 1;
    for (uint32_t t : p.target_triangles) tgt_used[t] = 1;
  }
  for (int s = 0; s < 2; ++s) {
    const Surface& m = s == 0 ? src : tgt;
    const std::vector<uint8_t>& used = s == 0 ? src_used : tgt_used;
    std::vector<uint32_t> rest;
    for (uint32_t t = 0; t < m.triangle_count(); ++t)
      if (!used[t]) rest.push_back(t);
    if (rest.empty()) continue;
    meshes.push_back(sub_mesh(m, rest));
    colours.push_back({0.55f, 0.55f, 0.55f, 1.0f});
    names.push_back(s == 0 ? "source_unmatched" : "target_unmatched");
    side.push_back(s);
  }
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const Vec3& p : src.positions) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  const float shift = float(1.2 * (hi - lo) + 0.1 * r.diagonal);
  std::vector<SceneMesh> scene;
  for (size_t i = 0; i < meshes.size(); ++i) {
    SceneMesh m{&meshes[i], std::vector<std::array<float, 4>>(meshes[i].positions.size(), colours[i]),
                {side[i] ? shift : 0.0f, 0, 0}, names[i]};
    scene.push_back(std::move(m));
  }
  return write_glb_scene(path, scene);
}

Status run(const MatchArgs& args) {
  MC_ASSIGN_OR_RETURN(MatchOptions o, match_options(args.flags));
  MC_ASSIGN_OR_RETURN(Surface src, load_surface(args.source));
  MC_ASSIGN_OR_RETURN(Surface tgt, load_surface(args.target));
  MC_ASSIGN_OR_RETURN(MatchResult r, match_meshes(src, tgt, o));
  const std::string text = match_json(r).dump(2) + "\n";
  if (!args.json.empty()) MC_RETURN_IF_ERROR(fmt::write_file_atomic(args.json, text));
  else std::fputs(text.c_str(), stdout);
  if (!args.glb.empty()) MC_RETURN_IF_ERROR(write_scene(args.glb, src, tgt, r));
  return Status::ok_status();
}

}  // namespace

void add_match_flags(CLI::App& app, MatchFlags& flags) {
  app.add_option("--seeding", flags.seeding,
                 "identity: seeds paired with their closest target points, ICP from the identity "
                 "(consecutive frames); descriptors: Gabor descriptor seeds (thesis ch. 3)")
      ->check(CLI::IsMember({"identity", "descriptors"}));
  app.add_option("--threshold", flags.threshold,
                 "acceptance: a patch is kept when its error / diag^2 is below this")
      ->check(CLI::PositiveNumber);
  app.add_option("--threads", flags.threads, "worker threads (0: all cores); results do not depend on it")
      ->check(CLI::Range(0, 256));
}

StatusOr<MatchOptions> match_options(const MatchFlags& flags) {
  MatchOptions o;
  o.seeding = flags.seeding == "descriptors" ? Seeding::kDescriptors : Seeding::kIdentity;
  o.max_error_rel = flags.threshold;
  o.threads = flags.threads;
  return o;
}

nlohmann::json match_json(const MatchResult& r) {
  nlohmann::json j;
  j["source_area_fraction"] = r.source_area_fraction;
  j["target_area_fraction"] = r.target_area_fraction;
  j["error_per_area"] = r.error_per_area;
  j["error_per_area_rel"] = r.error_per_area_rel;
  j["diagonal"] = r.diagonal;
  j["source_area"] = r.source_area;
  j["target_area"] = r.target_area;
  nlohmann::json patches = nlohmann::json::array();
  for (const MatchedPatch& p : r.patches) {
    std::vector<double> rot;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) rot.push_back(p.rotation(i, k));
    patches.push_back({{"source_area", p.source_area},
                       {"target_area", p.target_area},
                       {"error", p.error},
                       {"error_rel", p.error_rel},
                       {"source_triangles", p.source_triangles.size()},
                       {"target_triangles", p.target_triangles.size()},
                       {"rotation", rot},
                       {"translation", {p.translation.x(), p.translation.y(), p.translation.z()}}});
  }
  j["patches"] = std::move(patches);
  j["candidates"] = {{"matched", r.candidates},          {"valid", r.valid_candidates},
                     {"over_threshold", r.over_threshold}, {"sync_failed", r.sync_failed},
                     {"overlapping", r.overlapping}};
  return j;
}

int run_match_command(int argc, char** argv) {
  CLI::App app("mcmatch SRC TGT: globally bijective matching of two meshes (thesis ch. 5); "
               "subcommands: seeds, pair; mcmatch --sequence for a sequence table");
  MatchArgs args;
  app.add_option("SRC", args.source, "Source mesh")->required();
  app.add_option("TGT", args.target, "Target mesh")->required();
  app.add_option("--json", args.json, "Write the result as JSON here (default: stdout)");
  app.add_option("--out", args.glb, "Write source and target side by side, one colour per patch (GLB)");
  add_match_flags(app, args.flags);
  return run_tool("mcmatch", app, argc, argv, [&] { return run(args); });
}

}  // namespace mc::tools
