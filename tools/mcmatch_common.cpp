#include "tools/mcmatch_common.h"

#include "codec/mesh_io.h"
#include "matcher/preprocess.h"

namespace mc::tools {

StatusOr<match::Surface> load_surface(const std::string& path) {
  MC_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(path));
  MC_ASSIGN_OR_RETURN(match::PreprocessResult clean,
                      match::preprocess(mesh.positions, mesh.triangles));
  if (clean.surface.triangle_count() == 0) return bad_input(path + ": no usable triangles");
  return std::move(clean.surface);
}

}  // namespace mc::tools
