// Parametrization of a disk-topology patch into the plane (thesis §4.2, first paragraphs).
//
// The thesis used Peyré's Matlab toolbox [Pey09]; here the flattening is either our own
// fixed-border barycentric mapping (Tutte 1963 uniform weights, or Floater 2003 mean-value
// weights, boundary on a circle by arc length: injective by Tutte/Floater's theorem) or one
// of CGAL's Surface_mesh_parameterization methods (discrete authalic [Desbrun et al. 2002],
// discrete conformal [Eck et al. 1995], mean value, LSCM [Lévy et al. 2002], ARAP [Liu et al.
// 2008]). Whichever method runs, the result is checked here, not trusted: every triangle must
// have positive signed area and the boundary polygon must be simple. spec/MATCHING.md
// ("Parametrization, alignment and error") gives the measured comparison behind the default.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "matcher/surface.h"

namespace mc::match {

using Vec2 = Eigen::Vector2d;

enum class ParamMethod {
  kTutte,                  // own: uniform weights, circular border (Tutte 1963)
  kMeanValue,              // own: Floater mean-value weights, circular border (default)
  // own: mean-value weights averaged over both ends of each edge, circular border. Positive,
  // so still injective (Floater 2003 needs positive weights, not coordinates); symmetric, so
  // the solve is a Cholesky factorization instead of an LU.
  kSymmetricMeanValue,
  kCgalDiscreteAuthalic,   // CGAL, circular border
  kCgalDiscreteConformal,  // CGAL, circular border
  kCgalMeanValue,          // CGAL, circular border
  kCgalLscm,               // CGAL, free border (two pinned vertices)
  kCgalArap,               // CGAL, free border, LSCM initialisation
};
inline constexpr ParamMethod kAllParamMethods[] = {
    ParamMethod::kTutte,          ParamMethod::kMeanValue, ParamMethod::kSymmetricMeanValue,
    ParamMethod::kCgalDiscreteAuthalic, ParamMethod::kCgalDiscreteConformal,
    ParamMethod::kCgalMeanValue,  ParamMethod::kCgalLscm,
    ParamMethod::kCgalArap};
std::string_view param_method_name(ParamMethod m);

struct ParamOptions {
  ParamMethod method = ParamMethod::kMeanValue;
  // When `method` fails or is not injective, this one is tried (kMeanValue is injective by
  // Floater's theorem); set it equal to `method` to disable the fallback.
  ParamMethod fallback = ParamMethod::kMeanValue;
};

// uv per vertex of the patch. The uv layout is normalised: counter-clockwise (positive signed
// area), centred at the origin and scaled so that its area equals the patch's 3D area, so
// tolerances stay in the units of the mesh.
struct Parametrization {
  std::vector<Vec2> uv;
  std::vector<uint32_t> boundary;  // the boundary loop, counter-clockwise in uv
  ParamMethod method = ParamMethod::kMeanValue;  // the method that produced `uv`
};

// The barycentric (Tutte 1963 / Floater 2003) embedding behind our own flattenings and the
// alignment's fallback: every free vertex v solves sum_j w_vj (u_j - u_v) = 0, vertices with
// `fixed[v]` keep `uv[v]`. `corner_weights(i, j, l)` gives, for the corner at i of a triangle
// (i, j, l), the weights it adds to the edges (i, j) and (i, l). Returns `uv` with the free
// vertices solved; `context` prefixes the error of a singular system. `symmetric_weights`
// (the caller's promise that w_ij == w_ji) selects sparse Cholesky (LDLT), else sparse LU.
using CornerWeights = std::function<std::array<double, 2>(uint32_t i, uint32_t j, uint32_t l)>;
StatusOr<std::vector<Vec2>> barycentric_embedding(std::vector<Vec2> uv,
                                                  std::span<const uint8_t> fixed,
                                                  std::span<const Tri> triangles,
                                                  const CornerWeights& corner_weights,
                                                  std::string_view context,
                                                  bool symmetric_weights = false);

// The single boundary loop of a disk patch, oriented so that the patch lies on its left
// (that is, following each boundary triangle's own edge direction). Fails with kBadInput
// when the patch has no boundary, several loops, or a vertex on the boundary twice.
StatusOr<std::vector<uint32_t>> boundary_loop(const Surface& disk);

// Flattens a disk patch (one component, one boundary loop, Euler characteristic 1, every
// vertex used). Fails with kBadInput for other topologies, kInternal when the method fails,
// and kBadInput when the result is not injective (see check_injective).
StatusOr<Parametrization> parameterize(const Surface& disk, const ParamOptions& options = {});

// Injectivity of a planar triangulation of a disk. With every triangle positively oriented
// and a simple boundary polygon the map is an embedding (degree argument), so these two
// checks are sufficient.
struct InjectivityReport {
  uint32_t flipped = 0;     // triangles with signed area <= area_epsilon
  uint32_t boundary_crossings = 0;  // pairs of non-adjacent boundary edges that intersect
  bool injective() const { return flipped == 0 && boundary_crossings == 0; }
};
InjectivityReport check_injective(std::span<const Vec2> uv, std::span<const Tri> triangles,
                                  std::span<const uint32_t> boundary, double area_epsilon = 0.0);

// Distortion of the flattening, area-weighted over the 3D triangles, after scaling uv to the
// 3D area. With σ1, σ2 the singular values of each triangle's Jacobian: angle = mean of
// (σ1/σ2 + σ2/σ1)/2 (MIPS), area = mean of (σ1σ2 + 1/(σ1σ2))/2. Both are 1 for an isometry.
struct Distortion {
  double angle = 0.0;
  double area = 0.0;
};
Distortion param_distortion(const Surface& disk, std::span<const Vec2> uv);

// Signed area of a planar triangle (positive when counter-clockwise).
inline double signed_area(const Vec2& a, const Vec2& b, const Vec2& c) {
  return 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
}

}  // namespace mc::match
