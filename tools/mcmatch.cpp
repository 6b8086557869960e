// mcmatch: the matcher's command-line front end (thesis chs. 3-5), one subcommand per stage:
//   mcmatch seeds SRC TGT ...   seed point pairs (ch. 3, tools/mcmatch_seeds.cpp)
//   mcmatch pair SRC TGT ...    one matched patch pair (ch. 4, tools/mcmatch_pair.cpp)
// Exit codes: 0 ok, 1 usage, 2 bad input, 3 limits, 4 internal (base/status.h).
#include <CLI/CLI.hpp>

#include "tools/mcmatch_pair.h"
#include "tools/mcmatch_seeds.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  CLI::App app("mcmatch: match the surfaces of two meshes (thesis: matching of geometrically "
               "and topologically changing meshes)");
  app.require_subcommand(1);
  int exit_code = 0;
  mc::tools::add_seeds_command(app, &exit_code);
  mc::tools::add_pair_command(app, &exit_code);
  const int parsed = mc::tools::parse_command_line(app, argc, argv);
  if (parsed >= 0) return parsed;
  return exit_code;
}
