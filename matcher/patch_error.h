// Matching error of a patch pair (thesis §4.3, eqs. 4.14-4.23; derivation in Appendix 9.1).
//
// The two aligned parametrizations are overlaid ("merged parametrization"): every pair of
// overlapping source/target triangles is clipped exactly as convex polygons (Sutherland and
// Hodgman, "Reentrant polygon clipping", 1974) and each polygon is fanned into triangles.
// Inside one piece both the source and the target surface are affine in the uv coordinate, so
// the squared distance between mapped points is a quadratic in barycentrics and its integral
// has the closed form (4.19), E_t = A/6 (a·a + b·b + c·c + a·b + a·c + b·c), with a, b, c the
// differences of the piece's mapped corners (4.20). "A" is the piece's area on the surface the
// integral runs over: its source-surface area for E_source, its target-surface area for
// E_target (4.21). E_tot = sqrt(E_source² + E_target²) (4.22); Ẽ_tot = E_tot / (A_source +
// A_target) (4.23), with A_source and A_target the areas the overlay covers (equal to the
// patch areas once the source lies inside the target and unnecessary target triangles are
// gone); and Ẽ_tot / diag² with diag the bounding-box diagonal of both patches, unit-free.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/parameterize.h"

namespace mc::match {

// Closed form (4.19) of ∫ |p(λ) - q(λ)|² dA over a triangle of area `area` whose corners map
// p[k] -> q[k].
double triangle_pair_error(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q,
                           double area);

// One triangle of the merged parametrization: a counter-clockwise uv triangle lying inside
// source triangle `source_triangle` and target triangle `target_triangle`.
struct OverlayPiece {
  uint32_t source_triangle = 0;
  uint32_t target_triangle = 0;
  std::array<Vec2, 3> uv;
};

// The merged parametrization of two planar triangulations (indices must be valid).
std::vector<OverlayPiece> overlay(std::span<const Vec2> source_uv, std::span<const Tri> source_tris,
                                  std::span<const Vec2> target_uv, std::span<const Tri> target_tris);

struct PatchError {
  double e_source = 0.0;  // (4.21) over the source surface
  double e_target = 0.0;  // (4.21) over the target surface
  double e_tot = 0.0;     // (4.22)
  double e_tot_normalized = 0.0;  // Ẽ_tot (4.23)
  double e_tot_relative = 0.0;    // Ẽ_tot / diag²
  double area_source = 0.0;       // source area covered by the overlay
  double area_target = 0.0;       // target area covered by the overlay
  double source_coverage = 0.0;   // area_source / source patch area (1 when fully mapped)
  double diagonal = 0.0;          // bounding-box diagonal of both patches
  size_t pieces = 0;              // triangles of the merged parametrization
  std::vector<char> target_used;  // per target triangle: holds a piece of the overlay
};

// Error of the pair (source surface, its aligned uv) -> (target surface, its uv). The source
// surface is the ICP-aligned one. Fails with kInvalidArgument on mismatched sizes or indices.
StatusOr<PatchError> patch_error(const Surface& source, std::span<const Vec2> source_uv,
                                 const Surface& target, std::span<const Vec2> target_uv);

// The same from a merged parametrization computed before (validate_pair's); its pieces must
// index these triangles and lie in these uv coordinates.
StatusOr<PatchError> patch_error(const Surface& source, std::span<const Vec2> source_uv,
                                 const Surface& target, std::span<const Vec2> target_uv,
                                 std::span<const OverlayPiece> pieces);

}  // namespace mc::match
