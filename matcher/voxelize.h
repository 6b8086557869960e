// Voxelization of a surface: thesis §3.1, eqs. 3.1-3.2 (the fine occupancy F_fine and the
// coarse field F = α, the fraction of fine cells inside), plus the shell voxels the surface
// passes through, where §3.2 computes descriptors.
//
// The fine grid is never materialised. Every fine column along x, y and z keeps the exact
// crossings of the surface with its centre line (scan conversion of each triangle with a
// shared-edge rule, as in Nooruddin & Turk, "Simplification and repair of polygonal models
// using volumetric techniques", TVCG 2003). A fine sample is inside by a vote of the six
// half-rays from it along ±x, ±y, ±z (each votes by the parity of its crossings), so open
// meshes and small holes move only the samples whose rays leak out, not whole columns. Shell
// voxels (exact triangle-box overlap, Akenine-Möller, "Fast 3D triangle-box overlap testing",
// JGT 2001) get α from all their fine samples; every other voxel is wholly in or out and is
// decided by one sample.
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::match {

struct VoxelizeOptions {
  // Coarse voxels across the longest side of the bounding box (the thesis's λ; ch. 6 uses
  // λ = 1/16 of its unit meshes, the default is 64 across).
  int coarse_cells = 64;
  // Fine cells per coarse voxel and axis (λ / λ_fine; ch. 6: 256 / 16 = 16).
  int fine_per_coarse = 16;
  // Edge length of a coarse voxel in mesh units; > 0 overrides coarse_cells (the seed stage
  // uses one size for both meshes of a pair so that their descriptors compare).
  double voxel_size = 0.0;
  // Empty coarse voxels around the bounding box on every side. The descriptors need
  // l_max + β/2 + 1 = 11 with their defaults.
  int padding = 12;
  // Bounds on work and memory; larger inputs fail with kLimitExceeded.
  uint64_t max_coarse_voxels = uint64_t(1) << 24;
  uint64_t max_crossings = uint64_t(1) << 26;  // column crossings (8 bytes each, 3 axes)
  uint64_t max_shell_entries = uint64_t(1) << 26;  // (voxel, triangle) overlap candidates
};

struct VoxelGrid {
  std::array<int, 3> dims{0, 0, 0};  // coarse voxels per axis
  Vec3 origin = Vec3::Zero();        // corner of voxel (0, 0, 0)
  double voxel_size = 0.0;           // coarse voxel edge, mesh units
  int fine_per_coarse = 0;
  int padding = 0;                   // empty voxels on each side of the bounding box
  std::vector<float> alpha;          // α(x) of eq. 3.2 per voxel, x fastest, then y, then z
  std::vector<uint32_t> shell;       // linear indices of the shell voxels, ascending
  // Per shell voxel (same order as `shell`): the triangles that pass through it.
  Adjacency shell_triangles;

  size_t voxel_count() const { return alpha.size(); }
  size_t index(int x, int y, int z) const {
    return size_t(x) + size_t(dims[0]) * (size_t(y) + size_t(dims[1]) * size_t(z));
  }
  std::array<int, 3> coords(size_t i) const {
    const size_t nx = size_t(dims[0]), ny = size_t(dims[1]);
    return {int(i % nx), int((i / nx) % ny), int(i / (nx * ny))};
  }
  Vec3 center(size_t i) const {
    const std::array<int, 3> c = coords(i);
    return origin + voxel_size * Vec3(c[0] + 0.5, c[1] + 0.5, c[2] + 0.5);
  }
  // Voxel containing p, or false when p lies outside the grid.
  bool locate(const Vec3& p, std::array<int, 3>* out) const;
};

// Axis-aligned bounds (min, max) of the vertices that triangles use.
std::pair<Vec3, Vec3> used_bounds(const Surface& s);

// kInvalidArgument for a surface without triangles, kBadInput for triangle indices past the
// positions or non-finite coordinates.
Status check_surface(const Surface& s);

// Fails with kInvalidArgument for bad options or an empty surface, kBadInput for triangle
// indices past the positions or non-finite coordinates, kLimitExceeded past the limits.
StatusOr<VoxelGrid> voxelize(const Surface& s, const VoxelizeOptions& options = {});

}  // namespace mc::match
