// Non-rigid fit of a surface to another: where each vertex of a deforming surface lands on
// the next frame's surface, for a motion no rigid or piecewise-rigid one describes (a blob
// that squashes as it merges). Not in the thesis, whose matching is rigid per patch (§4.1,
// eq. 4.2); its ch. 7 asks for placement that respects the neighbouring patches, which this
// extends from the patches' motions to every vertex.
//
// Non-rigid ICP with a stiffness schedule (Amberg, Romdhani & Vetter, "Optimal Step Nonrigid
// ICP Algorithms for Surface Registration", CVPR 2007), with a displacement per vertex in place
// of their affine map per vertex: each step pairs every vertex with its closest point on the
// target, rejects pairs whose target triangle faces away from the vertex's current normal or
// that lie farther than `max_distance`, and solves
//
//   min_u  sum_i w_i [ (n_i . (x_i + u_i - c_i))^2 + point_weight |x_i + u_i - c_i|^2 ]
//          + stiffness sum_edges |u_i - u_j|^2 + anchor sum_i |u_i|^2
//
// (point-to-plane with a small point-to-point term, as the codec's region ICP; n_i the unit
// normal of the target triangle at c_i), one sparse symmetric positive definite system of 3n
// unknowns per step, then x += u. The membrane term on the displacements keeps neighbouring
// vertices moving alike, so the fitted surface slides along the target without bunching where
// the target shrinks (the closest points alone fold there). The stiffness falls step by step so
// that the fit follows the large scale first. Measured in spec/MATCHING.md "Non-rigid images".
#pragma once

#include <span>
#include <vector>

#include "matcher/closest_point.h"
#include "matcher/surface.h"

namespace mc::match {

struct NonrigidOptions {
  // Membrane weights of the successive steps, against a pair's unit weight.
  std::vector<double> stiffness = {100, 50, 30, 20, 10, 7, 5, 3, 2, 1, 1, 1, 0.5, 0.5};
  double point_weight = 0.1;  // point-to-point share of the data term
  double anchor = 1e-6;       // keeps vertices without a pair (and the system) determined
  // Pairs farther apart are rejected, in units of the source's mean edge length.
  double max_distance_edges = 4.0;
  // Pairs whose target triangle's normal is farther than this from the vertex's are rejected.
  double max_normal_angle_deg = 60.0;
};

// The positions of `surface`'s vertices fitted to `target` (whose closest points `finder`
// finds), starting from `start` (one position per vertex of `surface`). `start` comes back as
// it is when its size is not the vertex count or the surface has no triangle; a vertex that no
// pair pulls moves only with its neighbours.
std::vector<Vec3> nonrigid_fit(const Surface& surface, std::span<const Vec3> start,
                               const Surface& target, const ClosestPointFinder& finder,
                               const NonrigidOptions& options = {});

}  // namespace mc::match
