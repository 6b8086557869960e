// Iso-surface extraction for the corpus: samples a scalar field on a regular grid and
// extracts its zero level with OpenVDB's volumeToMesh at adaptivity 0 (Museth, "VDB:
// high-resolution sparse volumes with dynamic topology", ACM TOG 2013; the mesher is a
// dual, cell-centred marching-cubes variant that puts up to four points in an ambiguous
// voxel, so the output is a closed manifold when the level set does not touch the grid's
// border). Quads are split along their shorter diagonal.
#pragma once

#include <Eigen/Core>

#include <cstdint>

#include "base/status.h"
#include "codec/mesh.h"
#include "corpus/fields.h"

namespace mc::corpus {

struct ExtractOptions {
  // Voxels per axis across the domain cube [-1, 1]^3 (the shapes stay inside 0.95).
  uint32_t resolution = 48;
  // Grid offset in voxel units, each coordinate in [0, 1).
  Eigen::Vector3d jitter = Eigen::Vector3d::Zero();
};

// Resolutions outside [kMinResolution, kMaxResolution] are rejected (bounded memory).
inline constexpr uint32_t kMinResolution = 8;
inline constexpr uint32_t kMaxResolution = 256;

// The zero level of `field` as a triangle mesh, outward oriented (normals point to where the
// field is positive). Fails when the level is empty or touches the grid's border.
StatusOr<Mesh> extract_surface(const ScalarField& field, const ExtractOptions& options);

}  // namespace mc::corpus
