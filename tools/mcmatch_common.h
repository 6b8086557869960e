// What the mcmatch subcommands share: reading a mesh and preparing it for the matcher.
#pragma once

#include <string>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::tools {

// Reads a mesh file and preprocesses it (thesis ch. 2: weld, drop degenerate and duplicate
// triangles); kBadInput when nothing usable is left.
StatusOr<match::Surface> load_surface(const std::string& path);

}  // namespace mc::tools
