// mcmatch: the matcher's command-line front end (thesis chs. 3-6):
//   mcmatch SRC TGT ...         global bijective matching (ch. 5, tools/mcmatch_match.cpp)
//   mcmatch --sequence IN...    every consecutive pair, Table 6.1 / Fig. 6.1 (ch. 6,
//                               tools/mcmatch_sequence.cpp)
//   mcmatch seeds SRC TGT ...   seed point pairs (ch. 3, tools/mcmatch_seeds.cpp)
//   mcmatch pair SRC TGT ...    one matched patch pair (ch. 4, tools/mcmatch_pair.cpp)
// Exit codes: 0 ok, 1 usage, 2 bad input, 3 limits, 4 internal (base/status.h).
#include <CLI/CLI.hpp>

#include <string_view>

#include "tools/mcmatch_match.h"
#include "tools/mcmatch_pair.h"
#include "tools/mcmatch_seeds.h"
#include "tools/mcmatch_sequence.h"
#include "tools/tool_common.h"

int main(int argc, char** argv) {
  const std::string_view first = argc > 1 ? argv[1] : "";
  if (first != "seeds" && first != "pair") {
    for (int i = 1; i < argc; ++i)
      if (std::string_view(argv[i]) == "--sequence") return mc::tools::run_sequence_command(argc, argv);
    return mc::tools::run_match_command(argc, argv);
  }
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
