// `mcmatch seeds`: seed point pairs between two meshes (thesis ch. 3) as JSON and GLB.
//   mcmatch seeds SRC TGT [--json seeds.json] [--out seeds.glb] [--voxels 64] [--regions 4]
//                 [--min-curvature 1] [--probe-seed 0] [--threads 2]
// Hooked into mcmatch's dispatch by add_seeds_command (tools/mcmatch.cpp).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace mc::tools {

struct SeedsArgs {
  std::string source, target;
  std::string json, glb;
  int voxels = 64;             // coarse voxels across the longest side of both boxes
  int regions = 4;             // local regions per axis
  double min_curvature = 1.0;  // K_min on K · D²
  int probe_seed = 0;          // seed whose source voxel colours the target in --out
  int threads = 2;
};

// Runs the command; returns the tool exit code.
int run_seeds(const SeedsArgs& args);

// Adds the `seeds` subcommand; when it is chosen and parsed, run_seeds's exit code is stored
// in *exit_code.
CLI::App* add_seeds_command(CLI::App& app, int* exit_code);

}  // namespace mc::tools
