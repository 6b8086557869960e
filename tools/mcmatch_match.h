// `mcmatch SRC TGT`: the global bijective matching of two meshes (thesis ch. 5, Algorithm 4)
// and its result as JSON and as a GLB scene (source and target side by side, one colour per
// matched patch, like the thesis's Figs 6.2-6.3).
//   mcmatch SRC TGT [--json match.json] [--out match.glb] [--seeding identity|descriptors]
//                   [--threshold E] [--threads N]
// Run by mcmatch's dispatch (tools/mcmatch.cpp) when the first argument is not a subcommand.
#pragma once

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <string>

#include "base/status.h"
#include "matcher/global_match.h"

namespace mc::tools {

// Flags shared by the two-mesh mode and --sequence.
struct MatchFlags {
  std::string seeding = "identity";  // or "descriptors"
  double threshold = match::MatchOptions{}.max_error_rel;
  int threads = 0;
};
void add_match_flags(CLI::App& app, MatchFlags& flags);
StatusOr<match::MatchOptions> match_options(const MatchFlags& flags);

// The JSON of one result: source_area_fraction, target_area_fraction, error_per_area,
// error_per_area_rel, patches: [{source_area, target_area, error, rotation (3x3 row-major),
// translation}, ...] with p_target ≈ rotation · p_source + translation.
nlohmann::json match_json(const match::MatchResult& r);

// The two-mesh mode: argv without the program name's subcommand. Returns the exit code.
int run_match_command(int argc, char** argv);

}  // namespace mc::tools
