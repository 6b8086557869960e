// `mcmatch --sequence INPUT...`: global matching of every consecutive frame pair of a sequence
// and the thesis's sequence statistics (§5.2, ch. 6): the Table 6.1 columns per pair (matched
// area on source and target, error per area) with their means, the patch count, the patch
// persistence, and a plot of matched area and error per pair (like Fig. 6.1) as SVG.
//   mcmatch --sequence INPUT... [--report table.md] [--json table.json] [--plot plot.svg]
//           [--seeding identity|descriptors] [--threshold E] [--threads N]
// INPUT as for mcenc (a folder, a glob, a printf pattern or a list of files).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "matcher/global_match.h"

namespace mc::tools {

// Patch persistence (§5.2): a patch of pair k (frames k -> k+1) continues in a patch of pair
// k+1 when the latter's source triangles meet the former's target triangles (both on frame
// k+1). `longest` is the most pairs a chain spans; `from_first` the most pairs a chain that
// starts in pair 0 spans (the thesis's measure, "for an initially matched patch").
struct Persistence {
  uint32_t longest = 0;
  uint32_t from_first = 0;
};

// Incremental form: add the pairs' results in order. `target_triangle_count` is the
// triangle count of the pair's target frame.
class PersistenceTracker {
 public:
  void add(const match::MatchResult& pair, size_t target_triangle_count);
  Persistence result() const { return result_; }

 private:
  // Per triangle of the last target frame: longest chain ending there, and the longest one
  // ending there that started in pair 0 (0: none).
  std::vector<uint32_t> chain_, chain_first_;
  size_t pairs_ = 0;
  Persistence result_;
};

// The --sequence mode; returns the exit code.
int run_sequence_command(int argc, char** argv);

}  // namespace mc::tools
