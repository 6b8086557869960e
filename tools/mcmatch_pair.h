// `mcmatch pair`: match one seed pair between two meshes (thesis ch. 4) and write the result.
//   mcmatch pair SRC TGT [--seed i] [--target-seed j] [--triangles n] [--json pair.json]
//                [--out pair.glb]
// Hooked into mcmatch's dispatch by add_pair_command (tools/mcmatch.cpp).
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace mc::tools {

struct PairArgs {
  std::string source, target;
  uint32_t seed = 0;            // source seed vertex
  int64_t target_seed = -1;     // target seed vertex (-1: the target vertex nearest the source seed)
  double triangles = 500;       // source patch size, in mean source triangles
  std::string json, glb;
};

// Runs the command; returns the tool exit code (0 also for an invalid pair: see "valid").
int run_pair(const PairArgs& args);

// Adds the `pair` subcommand; when it is chosen and parsed, run_pair's exit code is stored in
// *exit_code.
CLI::App* add_pair_command(CLI::App& app, int* exit_code);

}  // namespace mc::tools
