// Iso-surface extraction with OpenVDB's volumeToMesh (see extract.h). The field is sampled
// densely (every voxel active, so the sign of the far inside is kept) and meshed at
// adaptivity 0; quads become two triangles split along the shorter diagonal.
#include "corpus/extract.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <cmath>
#include <exception>
#include <mutex>
#include <string>
#include <vector>

namespace mc::corpus {
namespace {

struct RawMesh {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
};

// Samples `field` at the (n + 1)^3 grid points; fails when the surface reaches the border.
StatusOr<openvdb::FloatGrid::Ptr> sample_grid(const ScalarField& field, uint32_t n,
                                              const Eigen::Vector3d& origin, double h) {
  using openvdb::Coord;
  const int last = int(n);
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
      openvdb::CoordBBox(Coord(0), Coord(last)));
  for (int i = 0; i <= last; ++i)
    for (int j = 0; j <= last; ++j)
      for (int k = 0; k <= last; ++k) {
        const Eigen::Vector3d p = origin + h * Eigen::Vector3d(i, j, k);
        float v = float(field(p));
        if (!std::isfinite(v)) return internal_error("field is not finite at a grid point");
        // An exact zero would put mesh points of neighbouring voxels on one spot.
        if (v == 0.0f) v = float(1e-6 * h);
        const bool border = i == 0 || j == 0 || k == 0 || i == last || j == last || k == last;
        if (border && v < 0)
          return invalid_argument("the shape reaches the border of the sampling grid");
        dense.setValue(Coord(i, j, k), v);
      }
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(1e30f);
  openvdb::tools::copyFromDense(dense, *grid, 0.0f);
  openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
  xform->postTranslate(openvdb::Vec3d(origin.x(), origin.y(), origin.z()));
  grid->setTransform(xform);
  return grid;
}

double squared_distance(const openvdb::Vec3s& a, const openvdb::Vec3s& b) {
  return double((a - b).lengthSqr());
}

Mesh triangulate(const RawMesh& raw) {
  Mesh mesh;
  mesh.positions.reserve(raw.points.size());
  for (const openvdb::Vec3s& p : raw.points) mesh.positions.push_back({p.x(), p.y(), p.z()});
  mesh.triangles.reserve(raw.triangles.size() + 2 * raw.quads.size());
  for (const openvdb::Vec3I& t : raw.triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
  for (const openvdb::Vec4I& q : raw.quads) {
    const auto& pts = raw.points;
    if (squared_distance(pts[q[0]], pts[q[2]]) <= squared_distance(pts[q[1]], pts[q[3]])) {
      mesh.triangles.push_back({q[0], q[1], q[2]});
      mesh.triangles.push_back({q[0], q[2], q[3]});
    } else {
      mesh.triangles.push_back({q[0], q[1], q[3]});
      mesh.triangles.push_back({q[1], q[2], q[3]});
    }
  }
  return mesh;
}

// Six times the signed volume enclosed by the mesh (positive when outward oriented).
double signed_volume6(const Mesh& mesh) {
  double v = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3f& a = mesh.positions[t[0]];
    const Vec3f& b = mesh.positions[t[1]];
    const Vec3f& c = mesh.positions[t[2]];
    v += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
         double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
         double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
  }
  return v;
}

}  // namespace

StatusOr<Mesh> extract_surface(const ScalarField& field, const ExtractOptions& options) {
  const uint32_t n = options.resolution;
  if (n < kMinResolution || n > kMaxResolution)
    return invalid_argument("resolution " + std::to_string(n) + " outside [" +
                            std::to_string(kMinResolution) + ", " +
                            std::to_string(kMaxResolution) + "]");
  for (int a = 0; a < 3; ++a)
    if (!(options.jitter[a] >= 0.0 && options.jitter[a] < 1.0))
      return invalid_argument("grid jitter must lie in [0, 1) voxels");
  static std::once_flag init_once;
  std::call_once(init_once, [] { openvdb::initialize(); });
  const double h = 2.0 / n;
  const Eigen::Vector3d origin = Eigen::Vector3d::Constant(-1.0) + h * options.jitter;
  try {
    MC_ASSIGN_OR_RETURN(openvdb::FloatGrid::Ptr grid, sample_grid(field, n, origin, h));
    RawMesh raw;
    openvdb::tools::volumeToMesh(*grid, raw.points, raw.triangles, raw.quads, 0.0, 0.0);
    Mesh mesh = triangulate(raw);
    if (mesh.empty()) return invalid_argument("the field has no surface inside the grid");
    if (signed_volume6(mesh) < 0)
      for (Triangle& t : mesh.triangles) std::swap(t[1], t[2]);
    return mesh;
  } catch (const std::exception& e) {
    return internal_error(std::string("iso-surface extraction failed: ") + e.what());
  }
}

}  // namespace mc::corpus
