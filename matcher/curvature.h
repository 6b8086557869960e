// Discrete Gaussian curvature by a local quadric fit: thesis §3.3, eqs. 3.18-3.22, after
// Gatzke & Grimm, "Estimating curvature on triangular meshes", IJSM 2006 [GS03] (also
// McIvor & Valkenburg, "A comparison of local surface geometry estimation methods", 1997).
//
// Around a vertex with unit normal n the frame of eq. 3.19 is e1 = (I - n nᵀ) x̂ normalised
// (ŷ when n is almost x̂), e3 = n, e2 = e3 × e1. The vertex and its ring neighbours, in that
// frame, give z = a x² + b x y + c y² + d x + e y + f (eq. 3.18) by least squares over m >= 6
// points (eqs. 3.20-3.21; solved by column-pivoting QR, the same minimiser as the normal
// equations but better conditioned), and K = (4ac - b²) / (1 + d² + e²)² (eq. 3.22).
//
// Units: the thesis's threshold K_min = 1 depends on the mesh's units, so K is reported as
// K · L² for a caller-chosen length L (CurvatureOptions::length_unit). The seed stage uses the
// diagonal of the bounding box of both meshes together, so the default K_min = 1 means "a
// radius of curvature below one box diagonal" at any scale (spec/MATCHING.md, "Matcher I").
#pragma once

#include <optional>
#include <vector>

#include "matcher/surface.h"

namespace mc::match {

struct CurvatureOptions {
  int min_points = 6;        // m of eq. 3.21, the vertex included; the thesis needs m >= 6
  int rings = 2;             // vertex rings always gathered
  int max_rings = 4;         // more rings are gathered, up to this, until min_points are there
  double length_unit = 1.0;  // K is reported in units of 1 / length_unit²
};

// What the fit needs of a surface, computed once.
struct CurvatureContext {
  const Surface* surface = nullptr;
  Adjacency neighbours;      // vertex_neighbours(surface)
  std::vector<Vec3> normals; // vertex_normals(surface)
};
CurvatureContext make_curvature_context(const Surface& s);

// K · length_unit² at vertex v, or nullopt when fewer than min_points vertices are reachable
// within max_rings, the normal is zero, or the fit is rank-deficient.
std::optional<double> gaussian_curvature(const CurvatureContext& ctx, uint32_t v,
                                         const CurvatureOptions& options = {});

// K at a surface point: the barycentric blend of its corners' K (corners without a value are
// left out); nullopt when no corner has one. `cache` (one entry per vertex, NaN = unknown)
// keeps the vertex values between calls.
std::optional<double> gaussian_curvature_at(const CurvatureContext& ctx, const SurfacePoint& p,
                                            const CurvatureOptions& options,
                                            std::vector<double>& cache);

}  // namespace mc::match
