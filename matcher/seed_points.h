// Seed point pairs: thesis §3.3 (with Figs. 3.6-3.8), driven by §3.1 (voxelize.h), §3.2
// (gabor_descriptors.h) and the curvature criterion of eqs. 3.18-3.22 (curvature.h).
//
// Both meshes are voxelized with one voxel size (the longest side of the two bounding boxes
// together over VoxelizeOptions::coarse_cells) so that their descriptors compare. Each grid is
// split into regions x regions x regions local regions relative to its own bounding box
// (ch. 6: 1/4 of the grid per axis). Every shell voxel is tied to the closest point of the
// surface to its centre (triangle + barycentrics, the improvement §4.1 suggests over the
// closest vertex, which is reported too) and to the Gaussian curvature there. Candidates are
// the shell voxels with |K| >= K_min (so flat regions never seed, Figs. 3.7-3.8) whose centre
// is near the surface. The thesis then takes, per region, the pair with the lowest E_{k,l}
// (eq. 3.17); measured on a re-tessellated rigid pair that gives 6 correct pairs of 53, as
// smooth surfaces have many look-alike voxels. So three steps are added (spec/MATCHING.md):
// E weighs every spectrum entry by one over its mean; a region proposes its most distinctive
// pairs (Lowe's ratio of best to second-best E away from the best, "Distinctive image
// features from scale-invariant keypoints", IJCV 2004), searching the target in the same and
// the adjacent regions; and only a set of pairs that agree on pairwise distances is kept
// (greedy form of Leordeanu & Hebert, ICCV 2005), one pair per region.
//
// Deterministic: the two meshes are processed on separate threads, each independently; ties
// are broken by the lowest voxel indices.
#pragma once

#include <cstdint>
#include <vector>

#include "base/status.h"
#include "matcher/curvature.h"
#include "matcher/gabor_descriptors.h"
#include "matcher/surface.h"
#include "matcher/voxelize.h"

namespace mc::match {

struct SeedOptions {
  VoxelizeOptions voxelize;    // voxel_size 0: longest side of both boxes / coarse_cells
  GaborOptions gabor;
  CurvatureOptions curvature;  // length_unit is replaced by the pair's box diagonal
  int regions = 4;             // local regions per axis (ch. 6: 1/4 of the grid per axis)
  double min_curvature = 1.0;  // K_min (ch. 6) applied to K · D², D the pair's box diagonal
  // Target regions searched for a source region: those within this many regions (0: the same
  // region only, as in the thesis).
  int search_margin = 1;
  // Distinctiveness (not in the thesis): a source voxel seeds only when its best E is at most
  // max_ratio times the best E of targets farther than exclusion_voxels from the best one;
  // the region's seed is then the most distinctive pair. max_ratio >= 1 turns it off and
  // picks the lowest E, as the thesis does.
  double max_ratio = 0.8;
  double exclusion_voxels = 3.0;
  // Only shell voxels whose centre is within this many voxels of the surface are matched, so
  // that compared descriptors see the surface at the same offset (not in the thesis).
  double near_surface_voxels = 0.3;
  // Geometric consistency (not in the thesis): each region proposes its candidates_per_region
  // most distinctive pairs; the largest set found greedily whose pairwise source and target
  // distances agree within consistency_voxels is kept, one pair per region. <= 0 turns it
  // off (each region's first candidate).
  int candidates_per_region = 20;
  double consistency_voxels = 1.0;
  int threads = 2;             // 1: both meshes on the calling thread; >= 2: one each
};

// The closest surface point to a shell voxel's centre.
struct VoxelAnchor {
  SurfacePoint point;
  Vec3 position = Vec3::Zero();
  uint32_t vertex = 0;        // closest vertex among the candidate triangles' corners
  double distance = 0.0;      // from the voxel centre to `position`
};

struct SeedPair {
  uint32_t source_voxel = 0, target_voxel = 0;  // grid indices in the two grids
  VoxelAnchor source, target;
  double distance = 0.0;                  // E_{k,l} (eq. 3.17)
  double source_curvature = 0.0;          // K · D² at the source point
  double target_curvature = 0.0;          // K · D² at the target point
  int region = 0;                         // x + regions * (y + regions * z)
};

struct SeedResult {
  std::vector<SeedPair> seeds;            // ordered by region
  VoxelGrid source_grid, target_grid;
  Descriptors source_descriptors, target_descriptors;  // of the grids' shells
  double curvature_unit = 0.0;            // D: curvatures are K · D²
};

// Closest point of `s` to the centre of shell voxel `shell_index` of `g`, found among the
// triangles through that voxel and its 26 neighbours (which contain every point within
// √3/2 voxels of the centre, so the answer is exact).
VoxelAnchor anchor_shell_voxel(const Surface& s, const VoxelGrid& g, size_t shell_index);

// Local region (x + regions * (y + regions * z)) of voxel `v`, relative to the grid's box.
int voxel_region(const VoxelGrid& g, size_t v, int regions);

StatusOr<SeedResult> find_seeds(const Surface& source, const Surface& target,
                                const SeedOptions& options = {});

}  // namespace mc::match
