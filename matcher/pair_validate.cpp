// Parametrization-pair validation (thesis §4.2, checks 1-4). Check 4 reuses the merged
// parametrization of §4.3 (matcher/patch_error): a target triangle is necessary when it
// holds a piece of the overlay.
#include "matcher/pair_validate.h"

#include <algorithm>
#include <cmath>

#include "matcher/manifold.h"
#include "matcher/patch_error.h"

namespace mc::match {

std::string_view pair_reject_name(PairReject r) {
  switch (r) {
    case PairReject::kNone: return "none";
    case PairReject::kSourceNotDisk: return "source_not_disk";
    case PairReject::kTargetNotDisk: return "target_not_disk";
    case PairReject::kSourceSelfIntersects: return "source_self_intersects";
    case PairReject::kTargetSelfIntersects: return "target_self_intersects";
    case PairReject::kSourceOutsideTarget: return "source_outside_target";
  }
  return "unknown";
}

namespace {

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Proper crossing: each segment's endpoints strictly on opposite sides (beyond `tol`).
bool properly_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double tol) {
  auto side = [tol](const Vec2& p, const Vec2& q, const Vec2& r) {
    const double len = (q - p).norm();
    const double s = len > 0.0 ? 2.0 * signed_area(p, q, r) / len : 0.0;  // signed distance
    return s > tol ? 1 : (s < -tol ? -1 : 0);
  };
  return side(c, d, a) * side(c, d, b) < 0 && side(a, b, c) * side(a, b, d) < 0;
}

bool is_disk(const PairPlanar& p) {
  return p.surface != nullptr && p.uv.size() == p.surface->vertex_count() &&
         check_manifold(p.surface->triangles, p.surface->vertex_count()).is_disk();
}

// Check 2: boundary vertices and edge midpoints of the source inside the target polygon, and
// no proper crossing of the two boundaries.
void check_containment(const PairPlanar& s, const PairPlanar& t, double tol, PairValidation& v) {
  const size_t ns = s.boundary.size(), nt = t.boundary.size();
  for (size_t i = 0; i < ns; ++i) {
    const Vec2& a = s.uv[s.boundary[i]];
    const Vec2& b = s.uv[s.boundary[(i + 1) % ns]];
    if (!inside_polygon(a, t.uv, t.boundary, tol)) ++v.outside_points;
    if (!inside_polygon(0.5 * (a + b), t.uv, t.boundary, tol)) ++v.outside_points;
    for (size_t j = 0; j < nt; ++j)
      if (properly_cross(a, b, t.uv[t.boundary[j]], t.uv[t.boundary[(j + 1) % nt]], tol))
        ++v.boundary_crossings;
  }
}

}  // namespace

bool inside_polygon(const Vec2& p, std::span<const Vec2> uv, std::span<const uint32_t> loop,
                    double tolerance) {
  const size_t n = loop.size();
  int winding = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = uv[loop[i]];
    const Vec2& b = uv[loop[(i + 1) % n]];
    if (segment_distance(p, a, b) <= tolerance) return true;
    if (a.y() <= p.y()) {
      if (b.y() > p.y() && signed_area(a, b, p) > 0.0) ++winding;
    } else if (b.y() <= p.y() && signed_area(a, b, p) < 0.0) {
      --winding;
    }
  }
  return winding != 0;
}

PairValidation validate_pair(const PairPlanar& source, const PairPlanar& target,
                             double tolerance) {
  PairValidation v;
  if (!is_disk(source)) return v.reject = PairReject::kSourceNotDisk, v;
  if (!is_disk(target)) return v.reject = PairReject::kTargetNotDisk, v;
  v.source = check_injective(source.uv, source.surface->triangles, source.boundary);
  if (!v.source.injective()) return v.reject = PairReject::kSourceSelfIntersects, v;
  v.target = check_injective(target.uv, target.surface->triangles, target.boundary);
  if (!v.target.injective()) return v.reject = PairReject::kTargetSelfIntersects, v;
  check_containment(source, target, tolerance, v);
  if (v.outside_points > 0 || v.boundary_crossings > 0)
    return v.reject = PairReject::kSourceOutsideTarget, v;
  std::vector<char> used(target.surface->triangle_count(), 0);
  v.overlay = overlay(source.uv, source.surface->triangles, target.uv, target.surface->triangles);
  for (const OverlayPiece& piece : v.overlay) used[piece.target_triangle] = 1;
  for (uint32_t t = 0; t < used.size(); ++t)
    if (used[t]) v.necessary_target_triangles.push_back(t);
  return v;
}

}  // namespace mc::match
