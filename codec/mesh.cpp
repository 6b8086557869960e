#include "codec/mesh.h"

#include <cmath>

namespace mc {

double Box3f::diagonal() const {
  if (!has_points) return 0.0;
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = double(max[a]) - double(min[a]);
    s += d * d;
  }
  return std::sqrt(s);
}

Box3f bounding_box(const Mesh& mesh) {
  Box3f box;
  for (const Vec3f& p : mesh.positions) box.extend(p);
  return box;
}

}  // namespace mc
