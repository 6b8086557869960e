// Synchronization of a new patch pair with accepted neighbours: thesis §5.1, eqs. 5.1-5.2,
// Algorithm 5 (see patch_sync.h for what is kept and what is skipped, and why).
#include "matcher/patch_sync.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <unordered_map>

#include "matcher/point_kd_tree.h"

namespace mc::match {

namespace {

double uv_extent(std::span<const Vec2> uv) {
  Vec2 lo = Vec2::Constant(HUGE_VAL), hi = -lo;
  for (const Vec2& p : uv) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return uv.empty() ? 0.0 : (hi - lo).norm();
}

Vec2 interpolate(std::span<const Vec2> uv, const Tri& t, double u, double v) {
  return (1.0 - u - v) * uv[t[0]] + u * uv[t[1]] + v * uv[t[2]];
}

// Checks 1-2 on the current pair.aligned, then the error and the map.
StatusOr<bool> finish_pair(PatchPair& pair, const PairOptions& options) {
  const double tol = options.contact_tolerance * uv_extent(pair.target_param.uv);
  pair.validation = validate_pair({&pair.source_aligned, pair.aligned.uv, pair.source_param.boundary},
                                  {&pair.target.mesh, pair.target_param.uv, pair.target_param.boundary},
                                  tol);
  if (!pair.validation.valid()) return false;
  const std::vector<OverlayPiece> pieces = std::move(pair.validation.overlay);
  pair.validation.overlay.clear();
  MC_ASSIGN_OR_RETURN(pair.error, patch_error(pair.source_aligned, pair.aligned.uv, pair.target.mesh,
                                              pair.target_param.uv, pieces));
  MC_ASSIGN_OR_RETURN(PatchMap map, PatchMap::create(pair.aligned.uv, pair.source.mesh.triangles,
                                                     pair.target_param.uv, pair.target.mesh.triangles));
  pair.map.emplace(std::move(map));
  return true;
}

StatusOr<SyncReport> sync_impl(PatchPair& pair, const SharedImages& shared,
                               const PairOptions& options, const SyncOptions& sync) {
  SyncReport report;
  const std::vector<uint32_t>& boundary = pair.source_param.boundary;
  const size_t n = pair.source.mesh.vertex_count();
  std::vector<uint8_t> is_shared(n, 0);
  for (uint32_t v : boundary) {
    const uint32_t parent = pair.source.vertex_ids[v];
    if (parent < shared.has_image.size() && shared.has_image[parent]) is_shared[v] = 1, ++report.shared_vertices;
  }
  if (report.shared_vertices == 0 && !sync.project_interior) {
    if (pair.map) return report;
    MC_ASSIGN_OR_RETURN(PatchMap map, PatchMap::create(pair.aligned.uv, pair.source.mesh.triangles,
                                                       pair.target_param.uv, pair.target.mesh.triangles));
    pair.map.emplace(std::move(map));
    return report;
  }

  std::unordered_map<uint32_t, uint32_t> local;  // parent target triangle -> local
  for (uint32_t t = 0; t < pair.target.triangle_ids.size(); ++t) local[pair.target.triangle_ids[t]] = t;
  auto invalid = [&](const char* why) {
    pair.valid = false;
    pair.reason = why;
    pair.map.reset();
    report.valid = false;
    return report;
  };
  // Algorithm 5, line 6: the shared vertices' anchors are their images in P_t's uv.
  std::vector<Vec2> anchor(n);
  for (uint32_t v = 0; v < n; ++v) {
    if (!is_shared[v]) continue;
    const SurfacePoint& q = shared.image[pair.source.vertex_ids[v]];
    const auto it = local.find(q.triangle);
    if (it == local.end()) return invalid("sync_image_outside_target");
    anchor[v] = interpolate(pair.target_param.uv, pair.target.mesh.triangles[it->second], q.u, q.v);
    report.max_anchor_shift = std::max(report.max_anchor_shift, (anchor[v] - pair.aligned.uv[v]).norm());
  }
  const std::vector<Vec2> laplacian_uv = pair.aligned.uv;
  if (sync.project_interior) {
    const NearbyClosestPoint closest(pair.target.mesh);
    std::vector<Vec2> uv(n);
    for (uint32_t v = 0; v < n; ++v) {
      if (is_shared[v]) {
        uv[v] = anchor[v];
        continue;
      }
      const SurfacePoint q = closest.query(pair.source_aligned.positions[v]);
      uv[v] = interpolate(pair.target_param.uv, pair.target.mesh.triangles[q.triangle], q.u, q.v);
    }
    pair.aligned.uv = uv;
    pair.aligned.steps = 1;
    pair.aligned.max_anchor_error = 0.0;
    MC_ASSIGN_OR_RETURN(const bool ok, finish_pair(pair, options));
    if (ok) return report.projected = true, report;
    if (report.shared_vertices > 0) {
      // The shared anchors folded the projection next to them: spread their displacement over
      // the patch with the Laplacian deformation, the projection (shared vertices at their own
      // closest points) as the rest shape.
      const NearbyClosestPoint& c = closest;
      std::vector<Vec2> rest = uv, targets(boundary.size());
      for (uint32_t v = 0; v < n; ++v)
        if (is_shared[v]) {
          const SurfacePoint q = c.query(pair.source_aligned.positions[v]);
          rest[v] = interpolate(pair.target_param.uv, pair.target.mesh.triangles[q.triangle], q.u, q.v);
        }
      for (size_t k = 0; k < boundary.size(); ++k) targets[k] = uv[boundary[k]];
      auto relaxed = laplacian_align(rest, pair.source_aligned.triangles, boundary, targets, options.align);
      if (relaxed.ok()) {  // a failed solve leaves the thesis's deformation below to try
        pair.aligned = std::move(relaxed).value();
        MC_ASSIGN_OR_RETURN(const bool ok2, finish_pair(pair, options));
        if (ok2) return report.projected = true, report;
      }
    }
    if (report.shared_vertices == 0) {  // back to the pair as patch_pair validated it
      pair.aligned.uv = laplacian_uv;
      MC_ASSIGN_OR_RETURN(const bool back, finish_pair(pair, options));
      if (!back) return invalid("sync_invalid_alignment");
      return report;
    }
  }
  std::vector<Vec2> targets(boundary.size());
  for (size_t k = 0; k < boundary.size(); ++k)
    targets[k] = is_shared[boundary[k]] ? anchor[boundary[k]] : laplacian_uv[boundary[k]];
  auto aligned = laplacian_align(pair.source_param.uv, pair.source_aligned.triangles, boundary, targets,
                                 options.align);
  if (!aligned.ok()) return invalid("sync_invalid_alignment");  // a singular solve: not a bug
  pair.aligned = std::move(aligned).value();
  MC_ASSIGN_OR_RETURN(const bool ok, finish_pair(pair, options));
  if (!ok) {
    invalid("sync_invalid_alignment");
    pair.reason += ": " + std::string(pair_reject_name(pair.validation.reject));
    return report;
  }
  return report;
}

}  // namespace

StatusOr<SyncReport> synchronize_pair(PatchPair& pair, const SharedImages& shared,
                                      const PairOptions& options, const SyncOptions& sync) {
  if (!pair.valid) return invalid_argument("synchronize_pair: the pair is not valid");
  if (shared.has_image.size() != shared.image.size())
    return invalid_argument("synchronize_pair: has_image and image differ in size");
  if (pair.aligned.uv.size() != pair.source.mesh.vertex_count() ||
      pair.source_param.uv.size() != pair.source.mesh.vertex_count() ||
      pair.target_param.uv.size() != pair.target.mesh.vertex_count())
    return invalid_argument("synchronize_pair: parametrizations do not match the patches");
  try {
    return sync_impl(pair, shared, options, sync);
  } catch (const std::exception& e) {
    return internal_error(std::string("synchronize_pair: ") + e.what());
  }
}

std::vector<std::optional<SurfacePoint>> boundary_images(const PatchPair& pair) {
  const std::vector<uint32_t>& boundary = pair.source_param.boundary;
  std::vector<std::optional<SurfacePoint>> out(boundary.size());
  if (!pair.map) return out;
  // One incident triangle and corner per source vertex.
  std::vector<std::pair<uint32_t, int>> corner(pair.source.mesh.vertex_count(), {UINT32_MAX, 0});
  const std::vector<Tri>& tris = pair.source.mesh.triangles;
  for (uint32_t t = 0; t < tris.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (corner[tris[t][size_t(k)]].first == UINT32_MAX) corner[tris[t][size_t(k)]] = {t, k};
  for (size_t i = 0; i < boundary.size(); ++i) {
    const auto [t, k] = corner[boundary[i]];
    if (t == UINT32_MAX) continue;
    const SurfacePoint p{t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
    std::optional<SurfacePoint> q = pair.map->to_target(p);
    if (!q) continue;
    q->triangle = pair.target.triangle_ids[q->triangle];
    out[i] = *q;
  }
  return out;
}

}  // namespace mc::match
