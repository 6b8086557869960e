// Alignment of the source parametrization onto the target parametrization by Laplacian mesh
// editing (thesis §4.2, eqs. 4.3-4.13; Sorkine, Cohen-Or, Lipman, Alexa, Rössl, Seidel,
// "Laplacian surface editing", SGP 2004; Au, Tai, Liu, Fu, "Dual Laplacian editing", 2006).
//
// The planar form of eq. 4.9: in 2D the similarity T_i has four unknowns (s, h, tx, ty),
// T_i = [[s, -h, tx], [h, s, ty]], and unlike the 3D linearisation it represents every
// rotation with isotropic scale exactly (s = r cos θ, h = r sin θ), so the linearisation the
// thesis warns about costs nothing here. T_i is solved per vertex from its one-ring (4.10-4.13)
// as a linear function of the unknown positions, and the energy (4.6) becomes one sparse
// linear least-squares problem solved with Eigen's SimplicialLDLT on the normal equations.
// Anchors are hard constraints (eliminated unknowns), so they sit exactly at their targets
// after the solve. The thesis iterates "until the anchors are at their targets"; here the
// iteration is over steps: when one solve folds a triangle, the anchor displacement is split
// into 2, 4, ... steps, each solved from the previous result as the rest shape; when all of
// them fold, a mean-value convex-combination map with the same hard anchors is the fallback
// (Floater 2003; measured and discussed in spec/MATCHING.md).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/parameterize.h"

namespace mc::match {

struct AlignOptions {
  int max_steps = 1;  // the largest number of incremental steps tried (powers of two)
  // When every Laplacian solve folds, try the convex-combination (mean-value) map with the
  // anchors fixed and keep whichever folds less (steps = 0 marks the fallback).
  bool fallback_embedding = true;
};

struct AlignResult {
  std::vector<Vec2> uv;    // deformed parametrization
  int steps = 0;           // incremental steps of the accepted solve; 0: the fallback map
  uint32_t flipped = 0;    // triangles with non-positive signed area in `uv`
  double max_anchor_error = 0.0;  // max |uv[anchor] - target| (0 up to rounding)
};

// Deforms `uv` (a planar triangulation, counter-clockwise) so that uv[anchors[k]] ==
// targets[k] while keeping each one-ring's Laplacian coordinates up to a similarity. Needs
// at least two distinct anchors. Returns the least-folded result found; callers check
// `flipped` (pair validation does).
StatusOr<AlignResult> laplacian_align(std::span<const Vec2> uv, std::span<const Tri> triangles,
                                      std::span<const uint32_t> anchors,
                                      std::span<const Vec2> targets,
                                      const AlignOptions& options = {});

}  // namespace mc::match
