// Patch-pair error through the merged parametrization (thesis §4.3, eqs. 4.19-4.23, Appendix
// 9.1): candidate triangle pairs from a uniform grid, convex clipping (Sutherland-Hodgman),
// fan triangulation, closed-form integral per piece with source and target areas.
#include "matcher/patch_error.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "matcher/patch_map.h"

namespace mc::match {

double triangle_pair_error(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q,
                           double area) {
  const Vec3 a = p[0] - q[0], b = p[1] - q[1], c = p[2] - q[2];  // (4.20)
  return area / 6.0 * (a.dot(a) + b.dot(b) + c.dot(c) + a.dot(b) + a.dot(c) + b.dot(c));
}

namespace {

// A convex polygon with at most 9 corners (a triangle clipped by three half-planes).
struct Polygon {
  std::array<Vec2, 12> v;
  int n = 0;
};

// Keeps the part of `in` left of the directed line a->b (Sutherland-Hodgman, one edge).
Polygon clip_half_plane(const Polygon& in, const Vec2& a, const Vec2& b) {
  Polygon out;
  for (int i = 0; i < in.n; ++i) {
    const Vec2& p = in.v[size_t(i)];
    const Vec2& q = in.v[size_t((i + 1) % in.n)];
    const double sp = signed_area(a, b, p), sq = signed_area(a, b, q);
    if (sp >= 0.0) out.v[size_t(out.n++)] = p;
    if ((sp > 0.0 && sq < 0.0) || (sp < 0.0 && sq > 0.0))
      out.v[size_t(out.n++)] = p + (sp / (sp - sq)) * (q - p);
    if (out.n > 9) break;  // cannot happen for convex input; guards the fixed array
  }
  return out;
}

Polygon clip_triangles(const std::array<Vec2, 3>& s, const std::array<Vec2, 3>& t) {
  Polygon poly;
  poly.n = 3;
  std::copy(s.begin(), s.end(), poly.v.begin());
  for (int k = 0; k < 3 && poly.n >= 3; ++k)
    poly = clip_half_plane(poly, t[size_t(k)], t[size_t((k + 1) % 3)]);
  return poly;
}

std::array<Vec2, 3> corners(std::span<const Vec2> uv, const Tri& t) {
  return {uv[t[0]], uv[t[1]], uv[t[2]]};
}

// 3D point of uv point x inside the triangle whose uv corners are `c`.
Vec3 lift(const Surface& s, uint32_t tri, const std::array<Vec2, 3>& c, const Vec2& x) {
  const Eigen::Vector3d w = planar_barycentrics(x, c[0], c[1], c[2]);
  return w(0) * s.corner(tri, 0) + w(1) * s.corner(tri, 1) + w(2) * s.corner(tri, 2);
}

Status check_pair(const Surface& s, std::span<const Vec2> uv, const char* which) {
  if (uv.size() != s.vertex_count())
    return invalid_argument(std::string("patch_error: ") + which + " uv size mismatch");
  for (const Tri& t : s.triangles)
    for (uint32_t v : t)
      if (v >= s.vertex_count())
        return invalid_argument(std::string("patch_error: ") + which + " index out of range");
  for (const Vec2& p : uv)
    if (!p.allFinite())
      return invalid_argument(std::string("patch_error: ") + which + " uv not finite");
  return Status::ok_status();
}

double box_diagonal(const Surface& a, const Surface& b) {
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
  for (const Surface* s : {&a, &b})
    for (const Vec3& p : s->positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return a.vertex_count() + b.vertex_count() > 0 ? (hi - lo).norm() : 0.0;
}

}  // namespace

std::vector<OverlayPiece> overlay(std::span<const Vec2> source_uv, std::span<const Tri> source_tris,
                                  std::span<const Vec2> target_uv, std::span<const Tri> target_tris) {
  std::vector<OverlayPiece> pieces;
  const TriangleGrid grid(target_uv, target_tris);
  std::vector<uint32_t> cand;
  for (uint32_t s = 0; s < source_tris.size(); ++s) {
    const std::array<Vec2, 3> sc = corners(source_uv, source_tris[s]);
    if (!(signed_area(sc[0], sc[1], sc[2]) > 0.0)) continue;  // folded: no area to carry
    const Vec2 lo = sc[0].cwiseMin(sc[1]).cwiseMin(sc[2]);
    const Vec2 hi = sc[0].cwiseMax(sc[1]).cwiseMax(sc[2]);
    grid.candidates(lo, hi, cand);
    for (uint32_t t : cand) {
      const std::array<Vec2, 3> tc = corners(target_uv, target_tris[t]);
      // Disjoint bounding boxes share no area: skip the clipping.
      const Vec2 tlo = tc[0].cwiseMin(tc[1]).cwiseMin(tc[2]);
      const Vec2 thi = tc[0].cwiseMax(tc[1]).cwiseMax(tc[2]);
      if ((tlo.array() > hi.array()).any() || (thi.array() < lo.array()).any()) continue;
      if (!(signed_area(tc[0], tc[1], tc[2]) > 0.0)) continue;
      const Polygon poly = clip_triangles(sc, tc);
      for (int k = 1; k + 1 < poly.n; ++k) {  // fan from corner 0
        const std::array<Vec2, 3> uv = {poly.v[0], poly.v[size_t(k)], poly.v[size_t(k + 1)]};
        if (signed_area(uv[0], uv[1], uv[2]) > 0.0) pieces.push_back({s, t, uv});
      }
    }
  }
  return pieces;
}

namespace {

// (4.19)-(4.23) over the pieces of a merged parametrization (inputs already checked).
PatchError integrate(const Surface& source, std::span<const Vec2> source_uv,
                     const Surface& target, std::span<const Vec2> target_uv,
                     std::span<const OverlayPiece> pieces) {
  PatchError e;
  e.target_used.assign(target.triangle_count(), 0);
  e.pieces = pieces.size();
  for (const OverlayPiece& piece : pieces) {
    const auto sc = corners(source_uv, source.triangles[piece.source_triangle]);
    const auto tc = corners(target_uv, target.triangles[piece.target_triangle]);
    std::array<Vec3, 3> p, q;
    for (size_t k = 0; k < 3; ++k) {
      p[k] = lift(source, piece.source_triangle, sc, piece.uv[k]);
      q[k] = lift(target, piece.target_triangle, tc, piece.uv[k]);
    }
    const double area_p = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    const double area_q = 0.5 * (q[1] - q[0]).cross(q[2] - q[0]).norm();
    e.e_source += triangle_pair_error(p, q, area_p);
    e.e_target += triangle_pair_error(p, q, area_q);
    e.area_source += area_p;
    e.area_target += area_q;
    e.target_used[piece.target_triangle] = 1;
  }
  e.e_tot = std::hypot(e.e_source, e.e_target);
  const double area = e.area_source + e.area_target;
  e.e_tot_normalized = area > 0.0 ? e.e_tot / area : 0.0;
  e.diagonal = box_diagonal(source, target);
  e.e_tot_relative = e.diagonal > 0.0 ? e.e_tot_normalized / (e.diagonal * e.diagonal) : 0.0;
  const double total = source.area();
  e.source_coverage = total > 0.0 ? e.area_source / total : 0.0;
  return e;
}

}  // namespace

StatusOr<PatchError> patch_error(const Surface& source, std::span<const Vec2> source_uv,
                                 const Surface& target, std::span<const Vec2> target_uv) {
  MC_RETURN_IF_ERROR(check_pair(source, source_uv, "source"));
  MC_RETURN_IF_ERROR(check_pair(target, target_uv, "target"));
  return integrate(source, source_uv, target, target_uv,
                   overlay(source_uv, source.triangles, target_uv, target.triangles));
}

StatusOr<PatchError> patch_error(const Surface& source, std::span<const Vec2> source_uv,
                                 const Surface& target, std::span<const Vec2> target_uv,
                                 std::span<const OverlayPiece> pieces) {
  MC_RETURN_IF_ERROR(check_pair(source, source_uv, "source"));
  MC_RETURN_IF_ERROR(check_pair(target, target_uv, "target"));
  for (const OverlayPiece& piece : pieces)
    if (piece.source_triangle >= source.triangle_count() ||
        piece.target_triangle >= target.triangle_count())
      return invalid_argument("patch_error: overlay piece indexes a missing triangle");
  return integrate(source, source_uv, target, target_uv, pieces);
}

}  // namespace mc::match
