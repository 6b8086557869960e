// One seed pair -> validated patch pair (thesis ch. 4: §4.1 extraction and ICP, §4.2
// parametrization, alignment and validation, §4.3 error). See patch_pair.h for the steps.
#include "matcher/patch_pair.h"

#include "matcher/point_kd_tree.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <exception>
#include <unordered_map>

namespace mc::match {

namespace {

// Adds the calling thread's CPU time since construction (or the last lap) to a counter, in
// milliseconds: stage costs stay meaningful on a loaded machine.
class Lap {
 public:
  Lap() : last_(thread_ms()) {}
  void to(double& counter) {
    const double now = thread_ms();
    counter += now - last_;
    last_ = now;
  }

 private:
  static double thread_ms() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  }
  double last_;
};

Surface transformed(const Surface& s, const RigidTransform& x) {
  Surface out = s;
  for (Vec3& p : out.positions) p = x.apply(p);
  return out;
}

Vec2 uv_of(const Surface& s, std::span<const Vec2> uv, const SurfacePoint& p) {
  const Tri& t = s.triangles[p.triangle];
  return (1.0 - p.u - p.v) * uv[t[0]] + p.u * uv[t[1]] + p.v * uv[t[2]];
}

double uv_extent(std::span<const Vec2> uv) {
  Vec2 lo = Vec2::Constant(HUGE_VAL), hi = -lo;
  for (const Vec2& p : uv) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return uv.empty() ? 0.0 : (hi - lo).norm();
}

// Step 4: anchors on the target parametrization, then the Laplacian deformation.
// When every solve with all boundary vertices anchored folds (closest points of neighbouring
// boundary vertices that cross over, or a non-convex anchor polygon), every 2nd, 4th, ...
// boundary vertex is anchored instead (at least `min_anchors`): the free boundary vertices
// then follow the Laplacian. The least-folded result is kept; validation judges it.
StatusOr<AlignResult> align_source(const PatchPair& pair, const PairOptions& options,
                                   int& anchor_stride) {
  const NearbyClosestPoint closest(pair.target.mesh);
  const std::vector<uint32_t>& boundary = pair.source_param.boundary;
  std::vector<Vec2> targets;
  targets.reserve(boundary.size());
  for (uint32_t v : boundary)
    targets.push_back(uv_of(pair.target.mesh, pair.target_param.uv,
                            closest.query(pair.source_aligned.positions[v])));
  MC_ASSIGN_OR_RETURN(AlignResult best,
                      laplacian_align(pair.source_param.uv, pair.source_aligned.triangles,
                                      boundary, targets, options.align));
  anchor_stride = 1;
  const size_t min_anchors = size_t(std::max(options.min_anchors, 2));
  for (size_t stride = 2; best.flipped > 0 && stride <= size_t(options.max_anchor_stride) &&
                          boundary.size() / stride >= min_anchors;
       stride *= 2) {
    std::vector<uint32_t> some;
    std::vector<Vec2> some_targets;
    for (size_t k = 0; k < boundary.size(); k += stride)
      some.push_back(boundary[k]), some_targets.push_back(targets[k]);
    MC_ASSIGN_OR_RETURN(AlignResult r,
                        laplacian_align(pair.source_param.uv, pair.source_aligned.triangles, some,
                                        some_targets, options.align));
    if (r.flipped < best.flipped) best = std::move(r), anchor_stride = int(stride);
  }
  return best;
}

// Step 5, check 4: keep only the necessary target triangles when they still form a disk.
Status trim_target(const Surface& target_mesh, PatchPair& pair) {
  const std::vector<uint32_t>& keep = pair.validation.necessary_target_triangles;
  if (keep.empty() || keep.size() == pair.target.mesh.triangle_count()) return Status::ok_status();
  std::vector<uint32_t> parent_ids;
  parent_ids.reserve(keep.size());
  for (uint32_t t : keep) parent_ids.push_back(pair.target.triangle_ids[t]);
  MC_ASSIGN_OR_RETURN(Patch trimmed, patch_from_triangles(target_mesh, parent_ids));
  if (!trimmed.valid()) return Status::ok_status();  // not a disk: keep the whole target
  // Trimmed triangle i is keep[i]: renumber the merged parametrization's target side.
  std::vector<uint32_t> renumber(pair.target.mesh.triangle_count(), UINT32_MAX);
  for (uint32_t i = 0; i < keep.size(); ++i) renumber[keep[i]] = i;
  for (OverlayPiece& piece : pair.validation.overlay)
    piece.target_triangle = renumber[piece.target_triangle];
  std::unordered_map<uint32_t, uint32_t> local;  // parent vertex -> old local vertex
  for (uint32_t v = 0; v < pair.target.vertex_ids.size(); ++v) local[pair.target.vertex_ids[v]] = v;
  std::vector<Vec2> uv(trimmed.vertex_ids.size());
  for (uint32_t v = 0; v < uv.size(); ++v) uv[v] = pair.target_param.uv[local.at(trimmed.vertex_ids[v])];
  trimmed.seed = pair.target.seed, trimmed.seed_position = pair.target.seed_position;
  pair.trimmed_target_triangles = uint32_t(pair.target.mesh.triangle_count() - keep.size());
  pair.target_param = {std::move(uv), trimmed.boundary_loop};
  pair.target = std::move(trimmed);
  return Status::ok_status();
}

// The arguments of one match_patch_pair call.
struct PairInputs {
  const Surface& source_mesh;
  const PatchContext& source_ctx;
  const SurfacePoint& source_seed;
  const Surface& target_mesh;
  const PatchContext& target_ctx;
  const SurfacePoint& target_seed;
  std::span<const uint8_t> source_excluded, target_excluded;
};

// Step 2, when the fit is unstable (Gelfand et al. 2003, see PairOptions::min_icp_stability):
// the motion from larger regions around the seeds, each step starting from the last motion.
// An unconverged fit is also retried on the larger regions. The regions do not depend on the
// target patch, so what the first target attempt found is reused by the later ones (`cache`).
struct RegionCache {
  bool tried = false;
  IcpResult icp;
  int steps = 0;
};

Status stabilise_icp(const PairInputs& in, const PairOptions& options, RegionCache& cache,
                     PatchPair& pair) {
  pair.icp_region_steps = 0;
  if (pair.icp.converged && pair.icp.stability >= options.min_icp_stability) return Status::ok_status();
  if (cache.tried) {
    if (cache.steps > 0) pair.icp = cache.icp, pair.icp_region_steps = cache.steps;
    return Status::ok_status();
  }
  cache.tried = true;
  // ICP needs neither region to be a disk: grow them without trimming or shrinking.
  PatchOptions region = options.patch;
  region.trim = false;
  region.shrink_to_disk = false;
  // As many source points as the patch has, and a bounded number of iterations: the larger
  // regions start next to the answer.
  IcpOptions icp = options.icp;
  icp.max_source_points = pair.source.mesh.vertex_count();
  icp.max_iterations = std::min(icp.max_iterations, 30);
  const double growth = std::max(options.icp_region_growth, 1.0);
  for (int step = 0; step < options.icp_region_steps; ++step) {
    if (pair.icp.converged && pair.icp.stability >= options.min_icp_stability) break;
    region.area *= growth;
    region.radius *= std::sqrt(growth);
    MC_ASSIGN_OR_RETURN(const Patch source, extract_patch(in.source_mesh, in.source_ctx,
                                                          in.source_seed, region,
                                                          in.source_excluded));
    MC_ASSIGN_OR_RETURN(const Patch target,
                        extract_patch(in.target_mesh, in.target_ctx, in.target_seed,
                                      target_options(region), in.target_excluded));
    if (source.mesh.vertex_count() == 0 || target.mesh.triangle_count() == 0) break;
    MC_ASSIGN_OR_RETURN(const IcpResult r, icp_align(source.mesh, target.mesh, pair.icp.transform,
                                                     icp, options.icp_constraint));
    if (!r.converged || (pair.icp.converged && r.stability <= pair.icp.stability)) break;
    pair.icp = r;
    ++pair.icp_region_steps;
  }
  cache.icp = pair.icp, cache.steps = pair.icp_region_steps;
  return Status::ok_status();
}

// Steps 2-5 for one target patch. Returns false (with pair.reason) when the pair is invalid.
StatusOr<bool> try_target(const PairInputs& in, const PairOptions& options, RegionCache& cache,
                          PatchPair& pair) {
  const Surface& target_mesh = in.target_mesh;
  Lap lap;
  if (options.icp_initial) {
    MC_ASSIGN_OR_RETURN(pair.icp, icp_align(pair.source.mesh, pair.target.mesh, *options.icp_initial,
                                            options.icp, options.icp_constraint));
  } else {
    MC_ASSIGN_OR_RETURN(pair.icp, icp_from_seeds(pair.source, pair.target, options.icp,
                                                 options.icp_constraint));
  }
  MC_RETURN_IF_ERROR(stabilise_icp(in, options, cache, pair));
  lap.to(pair.timings.icp);
  if (!pair.icp.converged) return pair.reason = "icp_not_converged", false;
  pair.source_aligned = transformed(pair.source.mesh, pair.icp.transform);
  auto target_param = parameterize(pair.target.mesh, options.param);
  lap.to(pair.timings.parametrize);
  if (!target_param.ok())  // a failed flattening makes the pair invalid, not the call
    return pair.reason = "target_parametrization: " + target_param.status().message(), false;
  pair.target_param = std::move(target_param).value();
  MC_ASSIGN_OR_RETURN(pair.aligned, align_source(pair, options, pair.anchor_stride));
  lap.to(pair.timings.align);
  const double tol = options.contact_tolerance * uv_extent(pair.target_param.uv);
  pair.validation = validate_pair({&pair.source_aligned, pair.aligned.uv, pair.source_param.boundary},
                                  {&pair.target.mesh, pair.target_param.uv, pair.target_param.boundary},
                                  tol);
  lap.to(pair.timings.validate);
  if (!pair.validation.valid())
    return pair.reason = std::string(pair_reject_name(pair.validation.reject)), false;
  if (options.trim_target) MC_RETURN_IF_ERROR(trim_target(target_mesh, pair));
  lap.to(pair.timings.validate);
  return true;
}

StatusOr<PatchPair> match_impl(const Surface& source_mesh, const PatchContext& source_ctx,
                               const SurfacePoint& source_seed, const Surface& target_mesh,
                               const PatchContext& target_ctx, const SurfacePoint& target_seed,
                               const PairOptions& options, std::span<const uint8_t> source_excluded,
                               std::span<const uint8_t> target_excluded) {
  PatchPair pair;
  Lap lap;
  MC_ASSIGN_OR_RETURN(pair.source, extract_patch(source_mesh, source_ctx, source_seed,
                                                 options.patch, source_excluded));
  lap.to(pair.timings.extract);
  if (!pair.source.valid()) {
    pair.reason = "source_patch: " + std::string(patch_reject_name(pair.source.reject));
    return pair;
  }
  auto source_param = parameterize(pair.source.mesh, options.param);
  lap.to(pair.timings.parametrize);
  if (!source_param.ok()) {
    pair.reason = "source_parametrization: " + source_param.status().message();
    return pair;
  }
  pair.source_param = std::move(source_param).value();
  PatchOptions target_opts = target_options(options.patch);
  RegionCache cache;
  for (int attempt = 0; attempt <= std::max(0, options.max_expansions); ++attempt) {
    pair.attempts = attempt + 1;
    MC_ASSIGN_OR_RETURN(pair.target, extract_patch(target_mesh, target_ctx, target_seed,
                                                   target_opts, target_excluded));
    lap.to(pair.timings.extract);
    target_opts.area *= options.expansion_factor;
    target_opts.radius *= std::sqrt(options.expansion_factor);
    if (!pair.target.valid()) {
      pair.reason = "target_patch: " + std::string(patch_reject_name(pair.target.reject));
      continue;
    }
    const PairInputs in{source_mesh, source_ctx, source_seed, target_mesh,
                        target_ctx,  target_seed, source_excluded, target_excluded};
    MC_ASSIGN_OR_RETURN(const bool ok, try_target(in, options, cache, pair));
    lap = Lap();
    if (!ok) continue;
    pair.reason.clear();
    pair.valid = true;
    break;
  }
  if (!pair.valid) return pair;
  lap = Lap();
  // The merged parametrization of check 4 is the error's too (§4.3): computed once.
  const std::vector<OverlayPiece> pieces = std::move(pair.validation.overlay);
  pair.validation.overlay.clear();
  MC_ASSIGN_OR_RETURN(pair.error, patch_error(pair.source_aligned, pair.aligned.uv,
                                              pair.target.mesh, pair.target_param.uv, pieces));
  lap.to(pair.timings.error);
  if (options.build_map) {
    MC_ASSIGN_OR_RETURN(PatchMap map, PatchMap::create(pair.aligned.uv, pair.source.mesh.triangles,
                                                       pair.target_param.uv,
                                                       pair.target.mesh.triangles));
    pair.map.emplace(std::move(map));
    lap.to(pair.timings.map);
  }
  return pair;
}

}  // namespace

StatusOr<PatchPair> match_patch_pair(const Surface& source_mesh, const PatchContext& source_ctx,
                                     const SurfacePoint& source_seed,
                                     const Surface& target_mesh, const PatchContext& target_ctx,
                                     const SurfacePoint& target_seed, const PairOptions& options,
                                     std::span<const uint8_t> source_excluded,
                                     std::span<const uint8_t> target_excluded) {
  if (!(options.expansion_factor >= 1.0) || options.max_expansions > 16)
    return invalid_argument("patch_pair: expansion_factor must be >= 1, max_expansions <= 16");
  try {
    return match_impl(source_mesh, source_ctx, source_seed, target_mesh, target_ctx, target_seed,
                      options, source_excluded, target_excluded);
  } catch (const std::exception& e) {
    return internal_error(std::string("patch_pair: ") + e.what());
  }
}

}  // namespace mc::match
