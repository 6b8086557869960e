#include "codec/frame_predictor.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "base/parallel.h"
#include "codec/fit_hits.h"
#include "codec/keyframe_codec.h"
#include "codec/region_flood.h"
#include "codec/same_connectivity.h"
#include "codec/seam_fill.h"
#include "codec/seam_strip.h"
#include "codec/seam_zipper.h"
#include "matcher/closest_point.h"
#include "matcher/icp.h"
#include "matcher/nonrigid_fit.h"
#include "matcher/patch_extract.h"
#include "matcher/point_kd_tree.h"
#include "matcher/surface_distance.h"
#include "matcher/union_find.h"

namespace mc {
namespace {

using match::Surface;
using match::Vec3;
using Vec3d = std::array<double, 3>;
constexpr uint32_t kNone = UINT32_MAX;

Vec3 to_eigen(const Vec3d& p) { return {p[0], p[1], p[2]}; }
Vec3 to_eigen(const Vec3f& p) { return {double(p[0]), double(p[1]), double(p[2])}; }
Vec3d to_array(const Vec3& p) { return {p.x(), p.y(), p.z()}; }
// The decoder stores positions as float: compare what it will output.
Vec3 as_float(const Vec3d& p) {
  return {double(float(p[0])), double(float(p[1])), double(float(p[2]))};
}

uint64_t edge_key(uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; }

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Vertices on a surface's open boundary or on a nonmanifold edge: a reused region must not
// reach them (its boundary would mix seams with the surface's own boundary).
std::vector<uint8_t> irregular_vertices(const Surface& s) {
  std::unordered_map<uint64_t, int> count;
  count.reserve(s.triangle_count() * 3);
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a > b) std::swap(a, b);
      ++count[edge_key(a, b)];
    }
  std::vector<uint8_t> out(s.vertex_count(), 0);
  for (const auto& [key, n] : count)
    if (n != 2) {
      out[size_t(key >> 32)] = 1;
      out[size_t(key & 0xffffffffu)] = 1;
    }
  return out;
}

// Calls fn(p) for the centroid of the triangle (a, b, c) and the points of a triangular grid
// over it with `n` intervals per side (n = 2: corners and edge midpoints).
template <typename Fn>
void for_grid_points(const Vec3& a, const Vec3& b, const Vec3& c, int n, Fn&& fn) {
  fn((a + b + c) / 3.0);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) fn(a + (b - a) * (i / double(n)) + (c - a) * (j / double(n)));
}

// The farthest point found on a triangle and its distance to the other surface.
struct TrianglePeak {
  double distance = 0.0;
  Vec3 point = Vec3::Zero();
};

// The hit of the last query on a surface, where the next one starts (points measured one
// after another are near each other: a triangle's grid, neighbouring triangles).
using Hint = std::optional<match::ClosestPointFinder::Hit>;
constexpr double kExact = -1.0;  // a `below` that measures every point exactly

// The closest point of `to` to p, or a bound within `below` (closest_or_below()), from `last`.
// An exact query starts from `last` itself: the walk costs more than it saves there.
const match::ClosestPointFinder::Hit& closest_from(const match::ClosestPointFinder& to,
                                                   const Vec3& p, double below, Hint& last) {
  if (!last)
    last = to.closest(p);
  else if (below < 0.0)
    last = to.closest(p, *last);
  else
    last = to.closest_or_below(p, *last, below);
  return *last;
}

// The largest distance to the surface of `to` from the points of that grid. A point within
// `below` of it may be bounded instead of measured (ClosestPointFinder::closest_or_below()):
// the result is exact where it is above `below`, and at most `below` where the exact one is.
TrianglePeak grid_peak(const Vec3& a, const Vec3& b, const Vec3& c,
                       const match::ClosestPointFinder& to, int n, double below, Hint& last) {
  TrianglePeak out{-1.0, a};
  for_grid_points(a, b, c, n, [&](const Vec3& p) {
    const double d = closest_from(to, p, below, last).distance;
    if (d > out.distance) out = {d, p};
  });
  return out;
}

// Seam and remainder triangles (those from index `first_seam` on) can be large (a fill triangle
// spans the gap between two boundaries): they are checked on a finer grid than the others.
constexpr int kGrid = 2, kSeamGrid = 8;
// Pattern-search steps of climb_to_peaks: from half a grid interval down to 1/64 of one.
constexpr int kClimbHalvings = 6;
constexpr int kClimbMoves = 48;

// The distance to another surface peaks on a triangle where that surface has a crease or a
// vertex, between the grid's points: on tvmc-collision frame 26 of session 11 a strip triangle
// 0.046 of the diagonal long was 1.10e-3 off the new frame at 0.425 of its long edge, where its
// grid of 8 intervals per side gave at most 0.96e-3; on frame 16 another was 1.02e-3 off inside,
// with its largest grid point at a corner (0.95e-3). So the check climbs from every local
// maximum of the grid above `above` (at most kClimbSeeds, the largest first) to its peak, by a
// pattern search over the triangle (six directions in barycentric coordinates, the step
// halved when no move gains).
constexpr int kClimbSeeds = 6;
TrianglePeak climb_to_peaks(const Vec3& a, const Vec3& b, const Vec3& c,
                            const match::ClosestPointFinder& to, double above, double below,
                            Hint& last) {
  static constexpr int kDi[6] = {1, -1, 0, 0, 1, -1}, kDj[6] = {0, 0, 1, -1, -1, 1};
  auto at = [&](double u, double v) { return a + (b - a) * u + (c - a) * v; };
  constexpr int n = kSeamGrid, side = n + 1;
  std::array<double, size_t(side * side)> grid;
  grid.fill(-1.0);
  // Grid points within `below` (at most `above`) of `to` may be bounded: none of them is a
  // seed, and each is below every seed it neighbours, measured or bounded.
  below = std::min(below, above);
  TrianglePeak best{closest_from(to, (a + b + c) / 3.0, below, last).distance, (a + b + c) / 3.0};
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Vec3 p = at(i / double(n), j / double(n));
      const double d = closest_from(to, p, below, last).distance;
      grid[size_t(i * side + j)] = d;
      if (d > best.distance) best = {d, p};
    }
  std::vector<std::pair<double, int>> seeds;  // (distance, i * side + j)
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double d = grid[size_t(i * side + j)];
      if (!(d > above)) continue;
      bool top = true;
      for (int k = 0; k < 6 && top; ++k) {
        const int ni = i + kDi[k], nj = j + kDj[k];
        if (ni >= 0 && nj >= 0 && ni + nj <= n && grid[size_t(ni * side + nj)] > d) top = false;
      }
      if (top) seeds.emplace_back(d, i * side + j);
    }
  std::sort(seeds.begin(), seeds.end(), std::greater<>());
  if (seeds.size() > size_t(kClimbSeeds)) seeds.resize(size_t(kClimbSeeds));
  for (const auto& [d0, index] : seeds) {
    double u = (index / side) / double(n), v = (index % side) / double(n), d = d0;
    double step = 0.5 / double(n);
    int moves = 0;
    for (int halving = 0; halving < kClimbHalvings && moves < kClimbMoves;) {
      bool moved = false;
      for (int k = 0; k < 6; ++k) {
        const double nu = u + kDi[k] * step, nv = v + kDj[k] * step;
        if (nu < 0.0 || nv < 0.0 || nu + nv > 1.0) continue;
        const double e = closest_from(to, at(nu, nv), kExact, last).distance;
        if (e > d) d = e, u = nu, v = nv, moved = true;
      }
      if (moved) {
        ++moves;
      } else {
        step *= 0.5;
        ++halving;
      }
    }
    if (d > best.distance) best = {d, at(u, v)};
  }
  return best;
}

// The check's measure of one triangle: its grid of `n` intervals per side; where that comes
// within `refine_above` of the other surface, the fine grid and the climbs to its peaks. Grid
// points within `below` (at most refine_above) of it may be bounded (grid_peak()), so the
// result is exact where it is above `below` and at most `below` where the exact one is; the
// climbs are measured exactly.
TrianglePeak measure_triangle(const Vec3& a, const Vec3& b, const Vec3& c,
                              const match::ClosestPointFinder& to, int n, double refine_above,
                              double below, Hint& last) {
  below = std::min(below, refine_above);
  // The fine grid's own maximum is the answer where it does not come near the bound.
  if (n >= kSeamGrid) return climb_to_peaks(a, b, c, to, refine_above, below, last);
  const TrianglePeak coarse = grid_peak(a, b, c, to, n, below, last);
  if (coarse.distance <= refine_above) return coarse;
  const TrianglePeak fine = climb_to_peaks(a, b, c, to, refine_above, below, last);
  return fine.distance > coarse.distance ? fine : coarse;
}

// In parallel over the triangles; a maximum, so the same on any number of threads. A triangle
// whose grid comes within `refine_above` of the bound is measured on the fine grid and climbed
// to its peak (measure_triangle()): the largest distance lies between the grid points of the
// triangles nearest the bound (static30 frame 9 of session 10: coarse grid and samples below
// 0.99x the bound, 1.023x it with 400,000 samples; tvmc-collision frame 26, above).
double largest_grid_distance(const Surface& from, const match::ClosestPointFinder& to,
                             size_t first_seam, int threads, double refine_above) {
  return parallel_max(
      from.triangle_count(), threads,
      [&](size_t begin, size_t end) {
        double out = 0.0;
        Hint last;
        for (size_t f = begin; f < end; ++f) {
          const match::Tri& t = from.triangles[f];
          const Vec3 &a = from.positions[t[0]], &b = from.positions[t[1]],
                     &c = from.positions[t[2]];
          // Only a point farther than the largest so far can change the answer.
          out = std::max(out, measure_triangle(a, b, c, to, f < first_seam ? kGrid : kSeamGrid,
                                               refine_above, out, last)
                                  .distance);
        }
        return out;
      },
      256);
}

// The largest distance from `samples` (in triangle order, so that each starts its search from
// the last one's hit) to the surface of `to`; in parallel, a maximum, so the same on any number
// of threads.
double largest_sample_distance(std::span<const match::AreaSample> samples,
                               const match::ClosestPointFinder& to, int threads) {
  return parallel_max(samples.size(), threads, [&](size_t begin, size_t end) {
    double out = 0.0;
    Hint last;
    for (size_t k = begin; k < end; ++k)
      out = std::max(out, closest_from(to, samples[k].point, out, last).distance);
    return out;
  });
}

// area_samples() in triangle order (largest_sample_distance()).
std::vector<match::AreaSample> samples_by_triangle(const Surface& s, uint32_t count,
                                                   uint64_t seed) {
  std::vector<match::AreaSample> out = match::area_samples(s, count, seed);
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& x, const auto& y) { return x.triangle < y.triangle; });
  return out;
}

// Splits the triangles in `tris` (all incident to vertex v) into fans connected through edges
// at v; returns the fan id per entry.
std::vector<uint32_t> fans_at(uint32_t v, std::span<const uint32_t> tris,
                              const std::vector<match::Tri>& triangles) {
  match::UnionFind uf(tris.size());
  for (size_t i = 0; i < tris.size(); ++i)
    for (size_t j = i + 1; j < tris.size(); ++j) {
      int shared = 0;
      for (uint32_t a : triangles[tris[i]])
        for (uint32_t b : triangles[tris[j]])
          if (a == b && a != v) ++shared;
      if (shared > 0) uf.unite(uint32_t(i), uint32_t(j));
    }
  std::vector<uint32_t> fan(tris.size());
  for (size_t i = 0; i < tris.size(); ++i) fan[i] = uf.find(uint32_t(i));
  return fan;
}

// A set of reference triangles that moves rigidly, and where each of its vertices lands on
// the new frame. Two sources fill it: the matcher's accepted patches (images through their
// bijective maps) and whole reference components aligned by ICP (images: closest points).
struct PatchInfo {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 translation = Vec3::Zero();
  std::vector<uint32_t> source_triangles;
  std::function<std::optional<Vec3>(uint32_t reference_vertex)> image;
  // For a component or a region of one (component_patches()): the triangle of
  // source_triangles that a flood over them starts from (codec/region_flood.h); kNone for the
  // matcher's patches.
  uint32_t seed = kNone;
};

// A deforming component's non-rigid fit (match::nonrigid_fit): per reference vertex its local
// index (kNone outside the component), per local vertex the fitted position and normal.
struct DeformedImages {
  std::vector<uint32_t> to_local;
  std::vector<Vec3> positions, normals;
};

PatchInfo make_patch_info(const match::MatchedPatch& p) {
  PatchInfo info;
  info.rotation = p.rotation;
  info.translation = p.translation;
  info.source_triangles = p.source_triangles;
  const auto& src = p.pair.source;
  std::unordered_map<uint32_t, uint32_t> local;  // parent source vertex -> local vertex
  local.reserve(src.vertex_ids.size());
  for (uint32_t l = 0; l < src.vertex_ids.size(); ++l) local.emplace(src.vertex_ids[l], l);
  // Each local vertex addressed as a corner of one local triangle.
  std::vector<match::SurfacePoint> corner(src.mesh.vertex_count());
  for (uint32_t t = uint32_t(src.mesh.triangle_count()); t-- > 0;)
    for (int k = 0; k < 3; ++k)
      corner[src.mesh.triangles[t][size_t(k)]] = {t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
  const match::MatchedPatch* patch = &p;
  info.image = [patch, local = std::move(local),
                corner = std::move(corner)](uint32_t v) -> std::optional<Vec3> {
    auto it = local.find(v);
    if (it == local.end() || !patch->pair.map) return std::nullopt;
    auto t = patch->pair.map->to_target(corner[it->second]);
    if (!t) return std::nullopt;
    return patch->pair.target.mesh.point(*t);
  };
  return info;
}

class Planner {
 public:
  Planner(const DecodedFrame& reference, const Mesh& frame, const KeyframeSettings& settings,
          const PredictorOptions& options, uint64_t useful_below, PredictorStats& stats)
      : ref_(reference),
        frame_(frame),
        settings_(settings),
        options_(options),
        useful_below_(useful_below),
        stats_(stats) {}

  StatusOr<std::optional<PredictedFrame>> run();

 private:
  Status prepare();
  // Whole components aligned by ICP (split into regions where one motion does not fit); with
  // `deformed`, the vertices of the components one motion does not fit land where their
  // non-rigid fit puts them. *deforming: whether there is such a component.
  std::vector<PatchInfo> component_patches(bool deformed, bool* deforming = nullptr) const;
  std::shared_ptr<const DeformedImages> fit_deformation(
      std::span<const uint32_t> tris, std::span<const std::vector<uint32_t>> parts,
      std::span<const match::RigidTransform> motions) const;
  // Reference triangles connected through shared vertices, among those with a nonzero label
  // (all of them when `labels` is empty).
  match::UnionFind vertex_connected(std::span<const uint32_t> labels) const;
  // Plans a predicted frame from patches_ (labels, placement, cover, seam, checks).
  StatusOr<std::optional<PredictedFrame>> plan();
  // plan() with the tight dead zone at the tight vertices (tight_fit) or the loose one
  // everywhere.
  StatusOr<std::optional<PredictedFrame>> plan_with(bool tight_fit);
  // A plan made again after one that found nothing: from the stats as they were `before` it,
  // with its time and rounds added.
  StatusOr<std::optional<PredictedFrame>> plan_again(
      const PredictorStats& before,
      const std::function<StatusOr<std::optional<PredictedFrame>>()>& again);
  bool tight_fit_ = true;
  // Per patch, the triangle the decoder's flood starts its label from (codec/region_flood.h);
  // empty when the patches are the matcher's, whose labels are coded as they are.
  std::vector<uint32_t> flood_seeds_;
  bool tightened_ = false;  // a plan of the current plan_with() marked vertices tight
  // One plan; `broad`: far places are dropped by far_fraction's broad rule from the first round.
  StatusOr<std::optional<PredictedFrame>> plan_once(bool broad);
  double lowest_over_bound_ = 0;  // of plan_once's failed checks: the lowest Hausdorff (rel.)
  void reset_plan();
  void initial_labels();
  void flood_relabel();
  bool clean_reuse();  // topology of the reused region; true if it changed
  bool clean_reuse_once();
  bool drop_chords();
  // The reference triangles to drop under the seam's folds: seam triangles that face away
  // from the new frame (see the definition).
  std::vector<uint32_t> reused_under_folds(const Mesh& reused) const;
  Status place_vertices(bool* changed);  // residuals; drops what misses the surface
  Status fit_offsets(int iterations);    // normal residuals fitted to the new vertices
  void toward_prediction(std::span<const double> target, std::span<const double> slack,
                         std::span<const Vec3> moved, std::span<const Vec3> dir);
  // The reused region as the decoder rebuilds it, with the splits of split_targets_
  // (refine_reuse()) in plan_.splits.
  StatusOr<DecodedFrame> decode_reuse();
  // Places a split at each target still inside the reuse (codec/reuse_split.h): plan_.splits,
  // the region split in place, a_origin_ and split_parent_.
  Status refine_reuse(Mesh& reused);
  Status cover(const DecodedFrame& reused);
  bool clean_remainder();
  // What the seam (codec/seam_zipper.h) needs of the plan.
  SeamInput seam_input(const DecodedFrame& reused) const;
  // The corners of the reused triangle closest to p (canonical indices), appended to `out`.
  void add_near(const Vec3& p, std::vector<uint32_t>& out) const;
  Status encode_remainder(const DecodedFrame& reused);  // plan_.remainder and weld_radius
  // Splits the remainder's seam triangles that lie off the new frame (see the definition).
  void refine_seam(Mesh& rem, std::vector<uint32_t>& weld, const Mesh& reused) const;
  bool derive_fill(Mesh& rem, std::vector<uint32_t>& weld, const Mesh& reused) const;
  Status code_strip(const Mesh& rem, std::span<const uint32_t> weld, const Mesh& reused);
  // One coding of the strip: the triangles not `in_draco`; the core vertices whose decoded
  // point could not be told are added to `unmapped` (and nothing is taken).
  Status try_strip(const Mesh& rem, std::span<const uint32_t> weld, const Mesh& reused,
                   std::span<const uint8_t> in_draco, std::vector<uint32_t>& unmapped);
  std::string seam_failure_;
  size_t t_irregular_edge_vertices_ = 0;     // of the new frame itself
  std::unordered_set<uint64_t> t_directed_;  // the new frame's directed edges
  std::unordered_set<uint32_t> t_pinched_;   // its vertices with several fans
  size_t t_pinched_count_ = 0;
  void drop_around(std::span<const uint32_t> reference_vertices, bool whole_components);
  // Drops the reuse `rings` rings of reference triangles deep around reference vertices.
  void drop_rings(std::vector<uint32_t> reference_vertices, int rings);
  // Drops the reuse around the far places of a plan over the bound (canonical indices), deeper
  // where an earlier round of the plan already dropped it nearby.
  void drop_far(std::span<const uint32_t> canonical);
  struct FarDrop {
    Vec3 at;    // a far reused vertex's reference position
    int rings;  // how deep the reuse around it was dropped
  };
  std::vector<FarDrop> far_drops_;  // of the current plan_once
  double edge_length_ = 0;          // mean edge length of the reference
  // Marks the reference vertices of `canonical` and their neighbours tight; true if any was
  // not.
  bool tighten_around(std::span<const uint32_t> canonical);
  // A point of the new frame inside the reused region that the decoded frame should pass
  // through: decode_reuse() splits the triangle descended from `reference_triangle` nearest to
  // it (spec/MATCHING.md "Splits inside the reuse").
  struct SplitTarget {
    uint32_t reference_triangle = 0;
    Vec3 at = Vec3::Zero();
    double distance = 0;  // of the place from the other surface (the farthest goes first)
  };
  // The places where a decoded plan and the new frame are more than `fraction` x the bound
  // apart (far_fraction: 0.95 in the first rounds, then 0.7): the reused vertices (canonical)
  // around each, and where a place lies inside the reuse within kSplitReach x the bound, a
  // split target instead (`unsplit`: the reused vertices of the others).
  struct FarPlaces {
    std::vector<uint32_t> reused, unsplit;
    std::vector<SplitTarget> splits;
  };
  StatusOr<FarPlaces> far_places(const DecodedFrame& decoded, double fraction) const;

  const DecodedFrame& ref_;
  const Mesh& frame_;
  const KeyframeSettings& settings_;
  const PredictorOptions& options_;
  // Payloads this large are not used (0: no limit): the encoder's bound, lowered to the best
  // candidate's size once there is one (run()).
  uint64_t useful_below_;
  PredictorStats& stats_;

  Surface R_, T_;
  match::Adjacency r_vt_, t_vt_;
  std::vector<uint8_t> r_irregular_, t_irregular_;
  std::vector<Vec3d> normals_;
  std::vector<Vec3> t_normals_;
  std::optional<match::ClosestPointFinder> t_finder_;
  std::optional<match::IcpTarget> t_icp_;  // T_ made ready once for every alignment to it
  std::vector<match::AreaSample> t_samples_;           // of the new frame, for the check
  std::optional<match::ClosestPointFinder> a_finder_;  // of the reused region (cover, zip)
  std::vector<Triangle> a_triangles_;                  // its triangles (canonical indices)
  std::vector<uint32_t> a_origin_;  // per triangle of the reused region: its reference triangle
  std::vector<SplitTarget> split_targets_;  // of the current plan_once
  // New-frame vertices that cover() found inside the reuse's footprint but more than the
  // cover tolerance (and at most kSplitReach x the bound) from it: islands of remainder the
  // seam could not reach, split instead.
  std::vector<SplitTarget> island_targets_;
  std::vector<uint32_t> split_parent_;  // per split vertex: a reference vertex beside it
  // Reused and split vertices: the canonical indices of the reused region as decoded.
  uint32_t region_vertex_count() const {
    return uint32_t(layout_.vertices.size() + split_parent_.size());
  }
  // The reference vertex of a canonical index (a split vertex: the one beside it).
  uint32_t reference_vertex(uint32_t canonical) const {
    const size_t n = layout_.vertices.size();
    return canonical < n ? layout_.vertices[canonical] : split_parent_[canonical - n];
  }
  // Adds the targets of a check over the bound, at most kSplitsPerTriangle per reference
  // triangle and kSplitShare of the reused triangles in all; true if one was added.
  bool add_split_targets(std::span<const SplitTarget> targets);
  double step_ = 0, tol_ = 0, diag_ = 0;
  // The distance above which the check measures a triangle on the fine grid and climbs to its
  // peaks (kRefineFraction of the bound).
  double refine_above() const;
  match::MatchResult match_;
  std::vector<PatchInfo> patches_;  // set by use_patches()
  void use_patches(std::vector<PatchInfo> patches);
  // A reference vertex placed by one patch: its image, its rigid motion, the two quantized
  // placements and which of the three leave the new frame's surface. A function of the vertex
  // and the patch alone, so place_vertices() computes it once for each pair while patches_
  // stays the same (it places the reuse again after every change of it, ~20 times a frame).
  struct Placement {
    uint32_t patch = kNone;
    std::optional<Vec3> image;
    Vec3d moved{}, pos_n{}, pos_v{};
    int32_t qn = 0;
    std::array<int32_t, 3> qv{};
    uint8_t fail_0 = 1, fail_n = 1, fail_v = 1;
  };
  std::vector<Placement> placements_;  // per reference vertex
  std::optional<FitHits> fit_hits_;    // fit_offsets()'s, from one call to the next
  std::vector<uint8_t> needs_fit_;  // per reused vertex: beyond the tolerance without residual
  std::vector<uint8_t> tight_;      // per reference vertex: residuals rounded, not slack, and
                                    // its rows fitted with the tight dead zone

  PredictedFrame plan_;
  ReuseLayout layout_;
  std::vector<uint8_t> in_b_;  // per frame triangle: in the remainder
  Seam seam_;  // snapped remainder and fill, corners kReusedBit | canonical index or new
};

// A new vertex is covered within this many times the tolerance: the reused region is another
// tessellation of the same surface, and the two differ between their vertices by the sum of
// their chord errors even where every vertex lies on the other surface.
constexpr double kCoverFactor = 2.0;
// A far place inside the reuse and within this many times the bound of the new frame is split
// (codec/reuse_split.h) before its reuse is dropped; farther, the new frame is new surface
// there (on tvmc-collision frames 19-24 the fillet that spreads over the slab, 4-20x the bound
// off the reference), which a vertex on it would not bring the reused triangles near.
constexpr double kSplitReach = 3.0;
// The decoded plan's Hausdorff distance is measured, both ways, on every triangle's corners,
// edge midpoints and centroid (largest_grid_distance()) and on kCheckSamples area-weighted
// samples (the samples of match::surface_distance() for the same seeds, but measured from
// the closest-point finders the plan already has); still a sample, so a plan must stay under
// this fraction of the bound. (With 20000 samples only and no margin, mcbench's own samples
// found 1.108e-3 on rigid30; a margin of 0.97 cost static30 a third of its predicted frames
// against 0.99.)
constexpr uint32_t kCheckSamples = 60000;
constexpr uint64_t kCheckSeed = 1;  // the new frame's samples; the decoded frame's: the next
// Plans redone with a tighter fit and rounded residuals around the far places before reuse is
// dropped there.
constexpr int kMaxTightenings = 3;
// Residual slack may take a fitted row's deviation up to this fraction of the bound.
constexpr double kSlackBudget = 0.85;
// The fit's rows pull only by what they deviate beyond this fraction of the bound (the dead
// zone of fit_offsets(); spec/MATCHING.md "Dead zone": 0.6, 0.7, 0.75, 0.8 measured).
constexpr double kFitDeadZone = 0.7;
// ... and rows at a vertex marked tight (around a place where a decoded plan was over the
// bound) beyond this smaller one: the fit pulls harder only where the bound needs it
// (spec/MATCHING.md "Dead zone", "Tighter where the check failed").
constexpr double kTightDeadZone = 0.4;
// A failed check drops the reuse around the decoded triangles farther than a fraction of the
// bound from the new frame (either way): 0.95 in the first three rounds, then 0.7 (the broad
// rule). (0.7 from the first round cut static30 frames to 90% reuse, 2.5-3.5 KB, where the only
// place over the bound was one seam triangle; 0.95 in every round left tvmc-collision frame 26
// over the bound after the 6 rounds.)
double far_fraction(int round, bool broad) { return !broad && round < 3 ? 0.95 : 0.7; }
// A plan that fails (above the bound, or at a seam after dropping far places) having come
// within this factor of the bound is planned once more with the broad rule from the first
// round (frames far above it, as on `blobs`, are not: the second plan would only double their
// time).
constexpr double kBroadRetryFactor = 1.5;
constexpr const char* kOverBound = "decoded Hausdorff distance above --max-error";
// (Not the whole payload, which also shrinks as the residuals of dropped reuse go. Either rule
// costs tvmc-collision frame 42, whose plan ends at 0.82x the keyframe after 26 rounds.)
constexpr const char* kNotSmaller =
    "the remainder alone grew as large as a predicted frame may be (--predicted-limit x the "
    "keyframe, or the smaller plan of a source tried before)";
// A plan's measured Hausdorff distance must stay under this fraction of the bound: the measure
// is still a sample. Session 10 took 0.97, as the grids alone underestimated by up to 4%; with
// the climb to the peaks (measure_triangle()) 0.99 keeps every frame of tvmc-collision, static30
// and rigid30 under 0.987e-3 by 400,000 samples, each frame's largest at a vertex
// (spec/MATCHING.md "Checks", "Peaks, session 11").
constexpr double kSampledMargin = 0.99;
// Triangles whose coarse grid comes within this fraction of the bound are checked on the fine
// grid (largest_grid_distance()). A distance can peak between the coarse grid's points at
// 1.4x their largest: with 0.8, four decoded frames were 1.004-1.044e-3 off their originals on a
// grid of 64 intervals per triangle (static30 frame 20 of session 12's stream; rigid30 frame 26
// and tvmc-collision frames 18 and 30 with the dead zone), each on a triangle whose coarse grid
// read 7.0-7.4e-4 (spec/MATCHING.md "Peaks between the coarse grid's points, session 13").
constexpr double kRefineFraction = 0.6;

double Planner::refine_above() const { return kRefineFraction * options_.max_error * diag_; }

Status Planner::prepare() {
  R_ = match::surface_from_arrays(ref_.mesh.positions, ref_.mesh.triangles);
  T_ = match::surface_from_arrays(frame_.positions, frame_.triangles);
  r_vt_ = match::vertex_triangles(R_);
  t_vt_ = match::vertex_triangles(T_);
  r_irregular_ = irregular_vertices(R_);
  t_irregular_ = irregular_vertices(T_);
  t_irregular_edge_vertices_ = irregular_edge_vertices(frame_.triangles).size();
  for (uint32_t v : pinched_vertices(frame_.triangles)) t_pinched_.insert(v);
  t_pinched_count_ = t_pinched_.size();
  for (const Triangle& t : frame_.triangles)
    for (int k = 0; k < 3; ++k) t_directed_.insert(edge_key(t[size_t(k)], t[size_t((k + 1) % 3)]));
  normals_ = reference_normals(ref_.mesh);
  t_normals_ = match::vertex_normals(T_);
  step_ = residual_step(ref_.mesh, settings_.quantization_bits);
  diag_ = bounding_box(frame_).diagonal();
  tol_ = 0.5 * options_.max_error * diag_;
  if (!(step_ > 0) || !(tol_ > 0)) return invalid_argument("predictor: empty frame");
  double length_sum = 0;
  for (const match::Tri& t : R_.triangles)
    for (int k = 0; k < 3; ++k)
      length_sum += (R_.positions[t[size_t(k)]] - R_.positions[t[size_t((k + 1) % 3)]]).norm();
  edge_length_ = R_.triangle_count() ? length_sum / double(3 * R_.triangle_count()) : 0.0;
  MC_ASSIGN_OR_RETURN(match::ClosestPointFinder finder, match::ClosestPointFinder::build(T_));
  t_finder_.emplace(std::move(finder));
  MC_ASSIGN_OR_RETURN(match::IcpTarget icp_target, match::IcpTarget::make(T_));
  t_icp_.emplace(std::move(icp_target));
  t_samples_ = samples_by_triangle(T_, kCheckSamples, kCheckSeed);
  return Status();
}

void Planner::initial_labels() {
  plan_.labels.assign(R_.triangle_count(), 0);
  plan_.patches.clear();
  for (const PatchInfo& p : patches_) {
    std::array<double, 9> rot;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rot[size_t(3 * r + c)] = p.rotation(r, c);
    auto motion = quantize_motion(rot, to_array(p.translation), step_, ResidualMode::kNormal);
    if (!motion.ok()) {
      plan_.patches.push_back(PatchMotion());  // keeps label numbering; reuses nothing
      continue;
    }
    plan_.patches.push_back(*motion);
    const uint32_t label = uint32_t(plan_.patches.size());
    for (uint32_t t : p.source_triangles)
      if (t < plan_.labels.size() && plan_.labels[t] == 0) plan_.labels[t] = label;
  }
  flood_seeds_.clear();
  const bool seeded = std::all_of(patches_.begin(), patches_.end(),
                                  [](const PatchInfo& p) { return p.seed != kNone; });
  if (!seeded) return;
  for (uint32_t k = 0; k < patches_.size(); ++k) {
    const uint32_t seed = patches_[k].seed;
    flood_seeds_.push_back(seed < plan_.labels.size() && plan_.labels[seed] == k + 1 ? seed
                                                                                     : kNone);
  }
}

// The labels as the decoder's flood gives them back (codec/region_flood.h), so that they cost a
// seed a region instead of their borders: from each patch's seed, and from a seed of its own for
// every piece of the reuse that no seed reaches (with the label it had). A patch
// whose seed left the reuse starts from its triangle nearest the old seed. Which triangles are
// reused does not change; a triangle may change patch near places where the reuse was dropped.
void Planner::flood_relabel() {
  if (flood_seeds_.empty()) return;
  std::vector<uint32_t>& labels = plan_.labels;
  for (uint32_t k = 0; k < flood_seeds_.size(); ++k) {
    uint32_t& seed = flood_seeds_[k];
    if (seed == kNone || labels[seed] == k + 1) continue;
    const Vec3 at = R_.positions[R_.triangles[seed][0]];
    seed = kNone;
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t f = 0; f < labels.size(); ++f) {
      if (labels[f] != k + 1) continue;
      const double d = (R_.positions[R_.triangles[f][0]] - at).squaredNorm();
      if (d < best) best = d, seed = f;
    }
  }
  std::vector<RegionSeed> seeds;
  for (uint32_t k = 0; k < flood_seeds_.size(); ++k)
    if (flood_seeds_[k] != kNone) seeds.push_back({flood_seeds_[k], k + 1});
  auto by_triangle = [](const RegionSeed& a, const RegionSeed& b) {
    return a.triangle < b.triangle;
  };
  std::sort(seeds.begin(), seeds.end(), by_triangle);
  std::vector<uint32_t> flooded;
  for (;;) {
    size_t unreached = 0;
    flooded = flood_labels(R_.triangles, R_.vertex_count(), labels, seeds, &unreached);
    if (unreached == 0) break;
    uint32_t f = 0;
    while (labels[f] == 0 || flooded[f] != 0) ++f;
    const RegionSeed extra{f, labels[f]};
    seeds.insert(std::upper_bound(seeds.begin(), seeds.end(), extra, by_triangle), extra);
  }
  labels = std::move(flooded);
  plan_.seeds = std::move(seeds);
}

bool Planner::clean_reuse() {
  auto& labels = plan_.labels;
  const uint64_t before = std::count_if(labels.begin(), labels.end(), [](uint32_t l) { return l; });
  const bool changed = clean_reuse_once();
  const uint64_t after = std::count_if(labels.begin(), labels.end(), [](uint32_t l) { return l; });
  stats_.dropped_topology += uint32_t(before - after);
  return changed;
}

bool Planner::clean_reuse_once() {
  bool changed = false;
  auto& labels = plan_.labels;
  for (size_t f = 0; f < labels.size(); ++f) {
    if (!labels[f]) continue;
    for (uint32_t v : R_.triangles[f])
      if (r_irregular_[v]) {
        labels[f] = 0;
        changed = true;
        break;
      }
  }
  // One fan of reused triangles per vertex.
  std::vector<uint32_t> tris;
  for (uint32_t v = 0; v < R_.vertex_count(); ++v) {
    tris.clear();
    for (uint32_t t : r_vt_.of(v))
      if (labels[t]) tris.push_back(t);
    if (tris.size() < 2) continue;
    const std::vector<uint32_t> fan = fans_at(v, tris, R_.triangles);
    if (std::all_of(fan.begin(), fan.end(), [&](uint32_t f) { return f == fan[0]; })) continue;
    // The largest fan stays (the first triangle's where it is one of the largest, else the
    // one of least id).
    std::vector<uint32_t> size(fan.size(), 0);  // per fan id
    for (uint32_t f : fan) ++size[f];
    uint32_t best = fan[0];
    for (uint32_t f = 0; f < size.size(); ++f)
      if (size[f] > size[best]) best = f;
    for (size_t i = 0; i < tris.size(); ++i)
      if (fan[i] != best) labels[tris[i]] = 0;
    changed = true;
  }
  changed |= drop_chords();
  // Components of at least min_component_triangles.
  match::UnionFind uf = vertex_connected(labels);
  std::vector<uint32_t> comp_size(labels.size(), 0);  // per root
  for (uint32_t f = 0; f < labels.size(); ++f)
    if (labels[f]) ++comp_size[uf.find(f)];
  for (uint32_t f = 0; f < labels.size(); ++f)
    if (labels[f] && comp_size[uf.find(f)] < options_.min_component_triangles) {
      labels[f] = 0;
      changed = true;
    }
  return changed;
}

// No interior edge of the reused region between two of its boundary vertices (a chord: a
// neck one triangle wide, or an ear): the seam snaps remainder vertices onto boundary vertices,
// and a remainder edge snapped onto both ends of a chord would lie over the reused triangles
// there (an edge with three triangles). Of the two triangles on a chord, the one with more
// corners on the boundary leaves the reuse (the lower index on a tie). True if one did.
bool Planner::drop_chords() {
  auto& labels = plan_.labels;
  // Whether a reused triangle has the directed edge a -> b (one around a has).
  auto reused_edge = [&](uint32_t a, uint32_t b) {
    for (uint32_t g : r_vt_.of(a)) {
      if (!labels[g]) continue;
      const match::Tri& t = R_.triangles[g];
      for (int k = 0; k < 3; ++k)
        if (t[size_t(k)] == a && t[size_t((k + 1) % 3)] == b) return true;
    }
    return false;
  };
  std::vector<uint8_t> on_boundary(R_.vertex_count(), 0);
  for (uint32_t f = 0; f < labels.size(); ++f) {
    if (!labels[f]) continue;
    const match::Tri& t = R_.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (!reused_edge(b, a)) on_boundary[a] = on_boundary[b] = 1;
    }
  }
  auto corners_on_boundary = [&](uint32_t f) {
    int n = 0;
    for (uint32_t v : R_.triangles[f]) n += on_boundary[v];
    return n;
  };
  std::vector<uint32_t> drop;
  for (uint32_t f = 0; f < labels.size(); ++f) {
    if (!labels[f]) continue;
    const match::Tri& t = R_.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (!on_boundary[a] || !on_boundary[b] || !reused_edge(b, a)) continue;
      uint32_t other = kNone;  // the reused triangle across the chord
      for (uint32_t g : r_vt_.of(a))
        if (g != f && labels[g] && std::count(R_.triangles[g].begin(), R_.triangles[g].end(), b))
          other = g;
      const int mine = corners_on_boundary(f),
                theirs = other == kNone ? -1 : corners_on_boundary(other);
      if (mine > theirs || (mine == theirs && f < other)) drop.push_back(f);
    }
  }
  for (uint32_t f : drop) labels[f] = 0;
  return !drop.empty();
}

// The residual mode of every patch and the vertices the fit must move. Residuals start at zero
// (the rigid motion alone) and the fit (fit_offsets()) gives normal offsets only where the
// surfaces are too far apart; a patch codes vectors (its vertices' images, quantized) where
// more than 10% of its vertices lie beyond the tolerance after the rigid motion and more than
// 2% still miss the surface along their normals. Vertices without an image or still beyond
// the tolerance, and triangles that fold, leave the reuse.
Status Planner::place_vertices(bool* changed) {
  *changed = false;
  flood_relabel();
  layout_ = reuse_layout(ref_.mesh, plan_.labels);
  const size_t n = layout_.vertices.size();
  std::vector<RigidMotion> motions;
  for (const PatchMotion& p : plan_.patches) motions.push_back(dequantize_motion(p, step_));
  // The pairs not placed yet: images in order (a patch map's locator keeps per-query state),
  // then in parallel which placements leave the new frame's surface.
  std::vector<uint32_t> fresh;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t v = layout_.vertices[i];
    const uint32_t k = layout_.owner[i];
    Placement& p = placements_[v];
    if (p.patch == k) continue;
    p = Placement();
    p.patch = k;
    p.image = patches_[k].image(v);
    if (!p.image) continue;
    fresh.push_back(v);
    const RigidMotion& m = motions[k];
    p.moved = m.apply({double(ref_.mesh.positions[v][0]), double(ref_.mesh.positions[v][1]),
                       double(ref_.mesh.positions[v][2])});
    const Vec3 d = *p.image - to_eigen(p.moved);
    const Vec3d nr = m.rotate(normals_[v]);
    const double s = d.dot(to_eigen(nr));
    p.qn = int32_t(std::clamp(std::lround(s / step_), -(1l << 30), 1l << 30));
    for (int a = 0; a < 3; ++a) {
      p.pos_n[size_t(a)] = p.moved[size_t(a)] + double(p.qn) * step_ * nr[size_t(a)];
      p.qv[size_t(a)] = int32_t(std::clamp(std::lround(d[a] / step_), -(1l << 30), 1l << 30));
      p.pos_v[size_t(a)] = p.moved[size_t(a)] + double(p.qv[size_t(a)]) * step_;
    }
  }
  parallel_ranges(fresh.size(), thread_count(options_.match.threads),
                  [&](size_t begin, size_t end) {
                    for (size_t j = begin; j < end; ++j) {
                      Placement& p = placements_[fresh[j]];
                      p.fail_0 = t_finder_->closest(as_float(p.moved)).distance > tol_;
                      p.fail_n = t_finder_->closest(as_float(p.pos_n)).distance > tol_;
                      p.fail_v = t_finder_->closest(as_float(p.pos_v)).distance > tol_;
                    }
                  });
  auto placed = [&](size_t i) -> const Placement& { return placements_[layout_.vertices[i]]; };
  // Per patch mode.
  const size_t np = plan_.patches.size();
  std::vector<uint64_t> count(np), failing_0(np), failing_n(np), nonzero(np);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = layout_.owner[i];
    ++count[k];
    failing_0[k] += placed(i).fail_0;
    failing_n[k] += placed(i).fail_n;
    nonzero[k] += placed(i).qn != 0;
  }
  // No residuals to start with (the issue's "skippable per patch"): the vertices beyond the
  // tolerance are marked for the fit, which switches the patch to normal residuals only if one
  // of them needs a nonzero offset (spec/MATCHING.md "Dead zone": starting every
  // vertex from its projection onto the new frame, as before session 13, cost static30 76% more
  // bytes with the same dead zone).
  for (size_t k = 0; k < np; ++k) {
    if (count[k] == 0) continue;
    const bool vectors =
        nonzero[k] != 0 && failing_0[k] * 10 > count[k] && failing_n[k] * 50 > count[k];
    plan_.patches[k].mode = vectors ? ResidualMode::kVector : ResidualMode::kNone;
  }
  plan_.residuals.clear();
  needs_fit_.assign(n, 0);
  std::vector<uint32_t> bad;
  std::vector<Vec3d> decoded(n);
  for (size_t i = 0; i < n; ++i) {
    const ResidualMode mode = plan_.patches[layout_.owner[i]].mode;
    // A vertex of a patch without residuals that the rigid motion leaves beyond the
    // tolerance is fitted (it gets one if it can be brought within it along its normal).
    const Placement& p = placed(i);
    const bool fails = mode == ResidualMode::kVector ? p.fail_v : p.fail_n;
    needs_fit_[i] = mode == ResidualMode::kNone && p.fail_0;
    if (fails) bad.push_back(layout_.vertices[i]);
    if (mode == ResidualMode::kVector)
      for (int a = 0; a < 3; ++a) plan_.residuals.push_back(p.qv[size_t(a)]);
    decoded[i] = mode == ResidualMode::kVector ? p.pos_v : p.moved;
  }
  // Folds: a reused triangle whose decoded normal turns away from its moved reference normal.
  std::vector<uint32_t> folded;
  for (uint32_t f = 0; f < plan_.labels.size(); ++f) {
    if (!plan_.labels[f]) continue;
    const match::Tri& t = R_.triangles[f];
    const Vec3 a = to_eigen(decoded[layout_.slot[t[0]]]), b = to_eigen(decoded[layout_.slot[t[1]]]),
               c = to_eigen(decoded[layout_.slot[t[2]]]);
    const Vec3 nd = (b - a).cross(c - a);
    const RigidMotion& m = motions[plan_.labels[f] - 1];
    const Vec3 nr = to_eigen(m.rotate(to_array(R_.triangle_cross(f))));
    if (!(nd.dot(nr) > 0.2 * nd.norm() * nr.norm())) folded.push_back(f);
  }
  stats_.dropped_vertices += uint32_t(bad.size());
  stats_.dropped_folds += uint32_t(folded.size());
  for (uint32_t v : bad)
    for (uint32_t t : r_vt_.of(v)) plan_.labels[t] = 0;
  for (uint32_t f : folded) plan_.labels[f] = 0;
  *changed = !bad.empty() || !folded.empty();
  return Status();
}

// Fitting the reused surface to the new frame. The reused region is another tessellation of
// (nearly) the same surface: even with every vertex on the new surface, the reused chords lie
// below it on convex parts and above it on concave ones, by up to the sagitta h^2 kappa / 8,
// so the two tessellations differ by about twice that (on the corpus: a frame copied onto the
// next is 1.3-1.8e-3 of the diagonal away from it at worst, 2.2e-4 RMS). A few Gauss-Newton
// steps of the linear least-squares problem
//
//   min  sum_rows z(r - J ds)^2 + lambda |ds|^2 + mu sum_edges (ds_i - ds_j)^2,
//   z(x) = sign(x) max(0, |x| - kFitDeadZone x bound)
//
// over the normal offsets ds of the free vertices move the reused surface towards the new one
// as surface fitting does (Hoppe et al., "Mesh optimization", SIGGRAPH 1993, the
// vertex-position step), but with a dead zone (the epsilon-insensitive loss of support vector
// regression, Vapnik 1995): a row closer than 0.7 x the bound pulls nothing, so the offsets go
// where the bound needs them and stay zero elsewhere, which is what costs the fewest bits; a row
// at a vertex marked tight (around a place where a decoded plan was over the bound) pulls beyond
// 0.4 x the bound, so that the fit there settles farther inside the bound. (Plain
// least squares pulled every vertex onto the other tessellation: on static30 a third of the
// residuals were nonzero, 7.1x per-frame Draco at equal RMS against 12.5x now.) Rows are
// two-sided, as the Hausdorff distance is:
// each new-frame vertex and triangle centroid against its closest reused triangle (J:
// barycentric weight times the cosine between the corner's offset direction and the triangle
// normal), and each reused vertex and triangle centroid against its closest new-frame
// triangle. (Measured on static 0-3: without the reused centroids the sampled distance from
// the decoded frame stayed 1.1-1.6e-3; Phong-projected targets, Boubekeur & Alexa 2008, and
// reweighting towards the largest rows did not help.) Free are the vertices beyond the tolerance
// after the rigid motion (place_vertices()) and the two rings around the places where the two
// surfaces are more than 0.6 x the bound apart; the others keep offset zero. A patch with a
// nonzero offset is then coded along normals. Offsets that would take a vertex beyond the bound
// (twice the tolerance) from the new surface are not taken. The fitted offsets are then quantized
// with the slack the rows leave (toward_prediction below). The vertices of a vector-coded patch
// are fitted alike, each from its image along the new frame's normal there, and a fitted one's
// vector is quantized again (rounded) with its offset added; until session 20 they stayed at
// their images, and the other tessellation's vertices between them were left to the remainder
// (spec/MATCHING.md "Non-rigid images": tvmc-collision 118,454 -> 114,010 bytes). The closest
// points are FitHits', which searches again only what the surface's changes can have changed
// (session 24: 2,133 -> 915 perf samples of the fit on a 30k-vertex blobs frame; the same plans
// but where a tie between two equally near triangles breaks the other way).
Status Planner::fit_offsets(int iterations) {
  const size_t n = layout_.vertices.size();
  if (n == 0 || iterations <= 0) return Status();
  std::vector<RigidMotion> motions;
  for (const PatchMotion& p : plan_.patches) motions.push_back(dequantize_motion(p, step_));
  // Current placement (place_vertices()): the rigid motion, offsets 0 along the moved normal;
  // vector-coded vertices at their images, offsets 0 along the new frame's normal there.
  std::vector<Vec3> moved(n), dir(n), rigid(n);
  std::vector<double> offset(n, 0.0);
  std::vector<uint8_t> vector_coded(n, 0);
  std::vector<size_t> first_residual(n, 0);  // of a vector-coded vertex, in plan_.residuals
  {
    size_t at = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t v = layout_.vertices[i];
      const RigidMotion& m = motions[layout_.owner[i]];
      moved[i] =
          to_eigen(m.apply({double(ref_.mesh.positions[v][0]), double(ref_.mesh.positions[v][1]),
                            double(ref_.mesh.positions[v][2])}));
      dir[i] = to_eigen(m.rotate(normals_[v]));
      const ResidualMode mode = plan_.patches[layout_.owner[i]].mode;
      rigid[i] = moved[i];
      first_residual[i] = at;
      if (mode == ResidualMode::kVector) {
        vector_coded[i] = 1;
        for (int a = 0; a < 3; ++a) moved[i][a] += double(plan_.residuals[at + size_t(a)]) * step_;
        dir[i] = T_.triangle_cross(t_finder_->closest(moved[i]).triangle).normalized();
      }
      at += size_t(residual_count(mode));
    }
  }
  std::vector<match::Tri> tris;
  std::vector<uint32_t> tri_ref;  // A's triangle -> reference triangle
  for (uint32_t f = 0; f < plan_.labels.size(); ++f)
    if (plan_.labels[f]) {
      const match::Tri& t = R_.triangles[f];
      tris.push_back({layout_.slot[t[0]], layout_.slot[t[1]], layout_.slot[t[2]]});
      tri_ref.push_back(f);
    }
  Surface A;
  A.positions.resize(n);
  A.triangles = tris;
  const match::Adjacency a_nb = match::vertex_neighbours(A);
  const double trigger = 0.6 * options_.max_error * diag_;
  const double loose_zone = kFitDeadZone * options_.max_error * diag_;
  const double tight_zone = kTightDeadZone * options_.max_error * diag_;
  const double lambda = 0.05, mu = 0.1;
  struct Row {
    std::array<uint32_t, 3> v;
    std::array<double, 3> j;
    double r;
  };
  std::vector<uint8_t> free(n, 0);
  for (size_t i = 0; i < n; ++i) free[i] = needs_fit_[i];
  // The last iteration's rows, updated by its step (linearly): the deviation the fit leaves.
  std::vector<Row> rows;
  if (!fit_hits_) {
    // The new frame's points: its regular vertices and the centroids of its regular triangles.
    std::vector<Vec3> t_points;
    for (uint32_t t = 0; t < T_.vertex_count(); ++t)
      if (!t_irregular_[t]) t_points.push_back(T_.positions[t]);
    for (uint32_t f = 0; f < T_.triangle_count(); ++f) {
      const match::Tri& t = T_.triangles[f];
      if (t_irregular_[t[0]] || t_irregular_[t[1]] || t_irregular_[t[2]]) continue;
      t_points.push_back((T_.positions[t[0]] + T_.positions[t[1]] + T_.positions[t[2]]) / 3.0);
    }
    fit_hits_.emplace(R_.vertex_count(), R_.triangle_count(), std::move(t_points));
  }
  const std::span<const Vec3> t_points = fit_hits_->t_points();
  const int threads = thread_count(options_.match.threads);
  for (int it = 0; it < iterations; ++it) {
    for (size_t i = 0; i < n; ++i) A.positions[i] = moved[i] + offset[i] * dir[i];
    if (!fit_hits_->update(A, layout_.vertices, tri_ref, *t_finder_, threads))
      return Status();  // nothing of positive area to fit
    rows.clear();
    std::vector<uint32_t> hot;  // reused vertices where the surfaces are too far apart
    const std::span<const match::ClosestPointFinder::Hit> t_hits = fit_hits_->t_hits();
    const std::span<const match::ClosestPointFinder::Hit> a_hits = fit_hits_->a_hits();
    auto against_reused = [&](const Vec3& p, const match::ClosestPointFinder::Hit& hit) {
      if (hit.distance > 3.0 * kCoverFactor * tol_) return;  // not over the reused region
      const match::Tri& tri = A.triangles[hit.triangle];
      const Vec3 nt = A.triangle_cross(hit.triangle).normalized();
      const match::TriangleProjection pr = match::project_on_triangle(
          p, A.positions[tri[0]], A.positions[tri[1]], A.positions[tri[2]]);
      const double w[3] = {1.0 - pr.u - pr.v, pr.u, pr.v};
      Row row{tri, {}, (p - hit.point).dot(nt)};
      for (int k = 0; k < 3; ++k) row.j[size_t(k)] = w[k] * dir[tri[size_t(k)]].dot(nt);
      if (std::abs(row.r) > trigger) hot.insert(hot.end(), tri.begin(), tri.end());
      rows.push_back(row);
    };
    for (size_t k = 0; k < t_points.size(); ++k) against_reused(t_points[k], t_hits[k]);
    size_t next_hit = 0;
    for (uint32_t i = 0; i < n; ++i) {
      const auto& hit = a_hits[next_hit++];
      const Vec3 nt = T_.triangle_cross(hit.triangle).normalized();
      Row row{{i, i, i}, {dir[i].dot(nt), 0.0, 0.0}, (hit.point - A.positions[i]).dot(nt)};
      if (std::abs(row.r) > trigger) hot.push_back(i);
      rows.push_back(row);
    }
    for (uint32_t f = 0; f < A.triangle_count(); ++f) {
      const match::Tri& t = A.triangles[f];
      const Vec3 c = (A.positions[t[0]] + A.positions[t[1]] + A.positions[t[2]]) / 3.0;
      const auto& hit = a_hits[next_hit++];
      const Vec3 nt = T_.triangle_cross(hit.triangle).normalized();
      Row row{t, {}, (hit.point - c).dot(nt)};
      for (int k = 0; k < 3; ++k) row.j[size_t(k)] = dir[t[size_t(k)]].dot(nt) / 3.0;
      if (std::abs(row.r) > trigger) hot.insert(hot.end(), t.begin(), t.end());
      rows.push_back(row);
    }
    // Two rings around the hot spots become free.
    for (int ring = 0; ring < 2; ++ring) {
      std::vector<uint32_t> next;
      for (uint32_t h : hot) {
        free[h] = 1;
        for (uint32_t w : a_nb.of(h)) next.push_back(w);
      }
      hot = std::move(next);
    }
    for (uint32_t h : hot) free[h] = 1;
    std::vector<uint32_t> unknown(n, kNone);
    uint32_t m = 0;
    for (size_t i = 0; i < n; ++i)
      if (free[i]) unknown[i] = m++;
    if (m == 0) break;
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
    for (const Row& row : rows) {
      // The dead zone: a row within it pulls nothing; beyond it, only by what is beyond.
      const bool tight =
          tight_fit_ && (tight_[layout_.vertices[row.v[0]]] || tight_[layout_.vertices[row.v[1]]] ||
                         tight_[layout_.vertices[row.v[2]]]);
      const double dead_zone = tight ? tight_zone : loose_zone;
      if (std::abs(row.r) <= dead_zone) continue;
      const double r = row.r > 0 ? row.r - dead_zone : row.r + dead_zone;
      for (int a = 0; a < 3; ++a) {
        const uint32_t ua = unknown[row.v[size_t(a)]];
        if (ua == kNone || row.j[size_t(a)] == 0.0) continue;
        rhs[ua] += row.j[size_t(a)] * r;
        for (int b = 0; b < 3; ++b) {
          const uint32_t ub = unknown[row.v[size_t(b)]];
          if (ub != kNone && row.j[size_t(b)] != 0.0)
            entries.emplace_back(ua, ub, row.j[size_t(a)] * row.j[size_t(b)]);
        }
      }
    }
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t ui = unknown[i];
      if (ui == kNone) continue;
      entries.emplace_back(ui, ui, lambda);
      for (uint32_t w : a_nb.of(i)) {
        // mu (ds_i - ds_w)^2 with a fixed neighbour's ds_w = 0.
        entries.emplace_back(ui, ui, mu);
        const uint32_t uw = unknown[w];
        if (uw != kNone) entries.emplace_back(ui, uw, -mu);
      }
    }
    Eigen::SparseMatrix<double> normal(m, m);
    normal.setFromTriplets(entries.begin(), entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(normal);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd ds = solver.solve(rhs);
    if (solver.info() != Eigen::Success || !ds.allFinite()) break;
    for (size_t i = 0; i < n; ++i)
      if (unknown[i] != kNone) offset[i] += ds[unknown[i]];
    for (Row& row : rows)
      for (int a = 0; a < 3; ++a)
        if (const uint32_t u = unknown[row.v[size_t(a)]]; u != kNone)
          row.r -= row.j[size_t(a)] * ds[u];
  }
  // Per vertex, the slack its residual may take (in steps) without a row it is in passing the
  // budget: a row's deviation moves by at most the largest change of its corners.
  std::vector<double> slack(n, options_.residual_slack);
  const double budget = kSlackBudget * options_.max_error * diag_;
  for (const Row& row : rows)
    for (int a = 0; a < 3; ++a)
      if (row.j[size_t(a)] != 0.0) {
        double& sv = slack[row.v[size_t(a)]];
        sv = std::min(sv, (budget - std::abs(row.r)) / step_);
      }
  // Quantize; a vertex stays at the rigid motion (a vector-coded one at its image) where its
  // offset would leave the bound.
  std::vector<int32_t> q(n, 0);
  std::vector<uint8_t> any(plan_.patches.size(), 0);
  {
    Hint last;
    for (size_t i = 0; i < n; ++i) {
      if (vector_coded[i] && free[i]) {
        const size_t first = first_residual[i];
        std::array<int32_t, 3> qv;
        Vec3d p;
        for (int a = 0; a < 3; ++a) {
          const double want = moved[i][a] + offset[i] * dir[i][a] - rigid[i][a];
          qv[size_t(a)] = int32_t(std::clamp(std::lround(want / step_), -(1l << 30), 1l << 30));
          p[size_t(a)] = rigid[i][a] + double(qv[size_t(a)]) * step_;
        }
        if (closest_from(*t_finder_, as_float(p), kCoverFactor * tol_, last).distance <=
            kCoverFactor * tol_)
          for (int a = 0; a < 3; ++a) plan_.residuals[first + size_t(a)] = qv[size_t(a)];
        continue;
      }
      if (vector_coded[i] || !free[i]) continue;
      const int32_t qi = int32_t(std::clamp(std::lround(offset[i] / step_), -(1l << 30), 1l << 30));
      Vec3d p;
      for (int a = 0; a < 3; ++a) p[size_t(a)] = moved[i][a] + double(qi) * step_ * dir[i][a];
      if (closest_from(*t_finder_, as_float(p), kCoverFactor * tol_, last).distance <=
          kCoverFactor * tol_)
        q[i] = qi;
      if (q[i] != 0) any[layout_.owner[i]] = 1;
    }
  }
  std::vector<int32_t> residuals;
  size_t at = 0;
  for (size_t k = 0; k < plan_.patches.size(); ++k)
    if (plan_.patches[k].mode == ResidualMode::kNone && any[k])
      plan_.patches[k].mode = ResidualMode::kNormal;
  // The vertices the fit left at zero are rounded (they stay zero): with slack, the nonzero
  // residuals around them would spread into them as their prediction, a delta of 0 for the
  // coder but a step off each (at equal RMS: tvmc-collision 2.06 -> 2.09x, static30 11.9 ->
  // 12.5x, rigid30 11.2 -> 10.3x; spec/MATCHING.md "Dead zone").
  std::vector<double> target(n);
  for (size_t i = 0; i < n; ++i) {
    target[i] = offset[i] / step_;
    if (!free[i]) slack[i] = 0.5;
  }
  for (size_t i = 0; i < n; ++i) {
    const uint32_t k = layout_.owner[i];
    const ResidualMode old_mode = vector_coded[i] ? ResidualMode::kVector : ResidualMode::kNone;
    const ResidualMode mode = plan_.patches[k].mode;
    if (mode == ResidualMode::kVector)
      for (int a = 0; a < 3; ++a) residuals.push_back(plan_.residuals[at + size_t(a)]);
    if (mode == ResidualMode::kNormal) residuals.push_back(q[i]);
    at += size_t(residual_count(old_mode));
  }
  plan_.residuals = std::move(residuals);
  toward_prediction(target, slack, moved, dir);
  return Status();
}

// Rate-distortion choice of the normal residuals. The fit gives each vertex a real offset o
// (in steps); rounding it is the most accurate choice, but any integer within `slack` steps of
// o keeps the vertex within slack x step of the fitted surface, and the one closest to the
// decoder's prediction (predicted_frame.h, ResidualPrediction) costs the fewest bits: delta 0
// where the prediction is within the slack. Vertices marked tight (near a place where a
// decoded plan was too far from the new frame) get slack 1/2, i.e. rounding. As in the
// fit, a choice that would take the vertex beyond the bound from the new surface is not taken.
void Planner::toward_prediction(std::span<const double> target, std::span<const double> slack,
                                std::span<const Vec3> moved, std::span<const Vec3> dir) {
  if (!(options_.residual_slack > 0.5)) return;
  const ResidualPrediction prediction(ref_.mesh, plan_.labels, plan_.patches);
  Hint last;
  for (uint32_t i = 0; i < layout_.vertices.size(); ++i) {
    if (plan_.patches[layout_.owner[i]].mode != ResidualMode::kNormal) continue;
    const double s = tight_[layout_.vertices[i]] ? 0.5 : std::max(0.5, slack[i]);
    const double lo = std::ceil(target[i] - s), hi = std::floor(target[i] + s);
    if (!(lo <= hi) || std::abs(lo) > double(1 << 30) || std::abs(hi) > double(1 << 30)) continue;
    const int32_t r =
        int32_t(std::clamp(double(prediction.predict(plan_.residuals, i, 0)), lo, hi));
    int32_t& current = plan_.residuals[prediction.first(i)];
    if (r == current) continue;
    const Vec3 p = moved[i] + double(r) * step_ * dir[i];
    if (closest_from(*t_finder_, as_float(to_array(p)), kCoverFactor * tol_, last).distance <=
        kCoverFactor * tol_)
      current = r;
  }
}

StatusOr<DecodedFrame> Planner::decode_reuse() {
  PredictedFrame reuse_only = plan_;
  reuse_only.splits.clear();
  reuse_only.remainder.clear();
  reuse_only.weld_radius = 0;
  reuse_only.weld_exceptions.clear();
  reuse_only.derived_fill = false;  // the last round's fill would close the region's holes
  reuse_only.strip_triangles = 0;
  reuse_only.strip.clear();
  MC_ASSIGN_OR_RETURN(
      DecodedFrame reused,
      reconstruct_predicted(ref_, reuse_only, settings_.quantization_bits, uint64_t(1) << 28));
  MC_RETURN_IF_ERROR(refine_reuse(reused.mesh));
  return reused;
}

// Splits inside the reuse (spec/MATCHING.md "Splits inside the reuse"). A reference triangle
// takes at most this many targets in a plan, and a plan at most kSplitShare of its reused
// triangles' count, in at most kSplitPasses checks over the bound.
constexpr int kSplitsPerTriangle = 3;
constexpr double kSplitShare = 0.125;
constexpr int kSplitPasses = 4;
// A target whose projection onto its triangle has a barycentric weight below this splits the
// edge opposite that corner (the crease it crosses lies along the edge), else the centroid.
constexpr double kEdgeSplitWeight = 0.2;

bool Planner::add_split_targets(std::span<const SplitTarget> targets) {
  size_t reused = 0;
  for (uint32_t l : plan_.labels) reused += l != 0;
  const size_t cap = size_t(kSplitShare * double(reused));
  // The farthest target of each reference triangle, farthest first.
  std::vector<SplitTarget> best;
  {
    std::vector<SplitTarget> sorted(targets.begin(), targets.end());
    std::stable_sort(sorted.begin(), sorted.end(), [](const SplitTarget& a, const SplitTarget& b) {
      return a.reference_triangle != b.reference_triangle
                 ? a.reference_triangle < b.reference_triangle
                 : a.distance > b.distance;
    });
    for (const SplitTarget& t : sorted)
      if (best.empty() || best.back().reference_triangle != t.reference_triangle) best.push_back(t);
    std::stable_sort(best.begin(), best.end(), [](const SplitTarget& a, const SplitTarget& b) {
      return a.distance > b.distance;
    });
  }
  std::unordered_map<uint32_t, int> per_triangle;
  for (const SplitTarget& t : split_targets_) ++per_triangle[t.reference_triangle];
  bool added = false;
  for (const SplitTarget& t : best) {
    if (split_targets_.size() >= cap) break;
    int& n = per_triangle[t.reference_triangle];
    if (n >= kSplitsPerTriangle) continue;
    ++n;
    split_targets_.push_back(t);
    added = true;
  }
  return added;
}

Status Planner::refine_reuse(Mesh& reused) {
  plan_.splits.clear();
  split_parent_.clear();
  a_origin_.clear();
  for (uint32_t f = 0; f < plan_.labels.size(); ++f)
    if (plan_.labels[f]) a_origin_.push_back(f);
  if (split_targets_.empty()) return Status();
  // The region's boundary vertices: an edge between two of them is not split (the seam
  // snaps onto both).
  std::vector<uint8_t> on_boundary(reused.vertex_count(), 0);
  std::vector<uint64_t> boundary;
  {
    std::unordered_set<uint64_t> directed;
    for (const Triangle& t : reused.triangles)
      for (int k = 0; k < 3; ++k) directed.insert(edge_key(t[size_t(k)], t[size_t((k + 1) % 3)]));
    for (const Triangle& t : reused.triangles)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
        if (!directed.count(edge_key(b, a)))
          on_boundary[a] = on_boundary[b] = 1, boundary.push_back(edge_key(a, b));
      }
  }
  std::unordered_map<uint32_t, std::vector<uint32_t>> descendants;  // reference -> region
  for (const SplitTarget& t : split_targets_) descendants.emplace(t.reference_triangle, 0);
  for (uint32_t i = 0; i < a_origin_.size(); ++i)
    if (auto it = descendants.find(a_origin_[i]); it != descendants.end()) it->second.push_back(i);
  const uint32_t reused_n = uint32_t(layout_.vertices.size());
  ReuseRefiner refiner(reused, boundary);
  // By reference triangle, so that the splits' triangles mostly ascend (their differences are
  // what the Splits field codes).
  std::vector<SplitTarget> ordered = split_targets_;
  std::stable_sort(ordered.begin(), ordered.end(), [](const SplitTarget& a, const SplitTarget& b) {
    return a.reference_triangle < b.reference_triangle;
  });
  for (const SplitTarget& target : ordered) {
    std::vector<uint32_t>& mine = descendants[target.reference_triangle];
    if (mine.empty()) continue;  // no longer reused
    // The descendant nearest to the target, and where the target projects onto it.
    uint32_t f = mine[0];
    match::TriangleProjection best;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (uint32_t g : mine) {
      const Triangle& t = reused.triangles[g];
      const Vec3 a = to_eigen(reused.positions[t[0]]), b = to_eigen(reused.positions[t[1]]),
                 c = to_eigen(reused.positions[t[2]]);
      const match::TriangleProjection pr = match::project_on_triangle(target.at, a, b, c);
      const double d2 = (pr.point(a, b, c) - target.at).squaredNorm();
      if (d2 < best_d2) best = pr, best_d2 = d2, f = g;
    }
    const Triangle t = reused.triangles[f];
    const double w[3] = {1.0 - best.u - best.v, best.u, best.v};
    const int k = int(std::min_element(w, w + 3) - w);
    uint8_t kind = 0;
    if (w[k] < kEdgeSplitWeight) {
      const uint32_t a = t[size_t((k + 1) % 3)], b = t[size_t((k + 2) % 3)];
      if (!(on_boundary[a] && on_boundary[b])) kind = uint8_t((k + 1) % 3 + 1);
    }
    auto place = refiner.place(f, kind);
    if (!place.ok() && kind != 0) kind = 0, place = refiner.place(f, 0);
    if (!place.ok()) continue;
    const Vec3 base(place->base[0], place->base[1], place->base[2]);
    const Vec3 normal(place->normal[0], place->normal[1], place->normal[2]);
    const Vec3 on_frame = t_finder_->closest(base).point;
    const double along = normal.dot(on_frame - base);
    // A base whose nearest point of the new frame lies farther than the reach is not where
    // the target is (the frame folds back there): no split.
    if (!(std::abs(along) <= kSplitReach * options_.max_error * diag_)) continue;
    const double steps = along / step_;
    const ReuseSplit split{f, kind, int32_t(std::lround(steps))};
    const uint32_t across = place->across;
    const uint32_t first_new = uint32_t(reused.triangles.size());
    // The refiner's work bound (reuse_split.h) counts this side's scans twice (place() above,
    // then apply()), so a plan never holds splits that the decoder's bound would refuse; past
    // it, no more splits (apply() changes nothing when it fails).
    if (!refiner.apply(split, step_).ok()) break;
    plan_.splits.push_back(split);
    on_boundary.push_back(0);  // a split vertex is inside the region
    const uint32_t corner = t[size_t(kind == 0 ? 0 : kind - 1)];
    split_parent_.push_back(corner < reused_n ? layout_.vertices[corner]
                                              : split_parent_[corner - reused_n]);
    // The new triangles: the first descends from f's reference triangle, the second from the
    // other triangle's (an edge split) or f's again.
    a_origin_.push_back(target.reference_triangle);
    mine.push_back(first_new);
    const uint32_t second = kind == 0 ? target.reference_triangle : a_origin_[across];
    a_origin_.push_back(second);
    if (auto it = descendants.find(second); it != descendants.end())
      it->second.push_back(first_new + 1);
  }
  stats_.reuse_splits = uint32_t(plan_.splits.size());
  return Status();
}

// A seam triangle facing away from the new frame is a fold. Where the reused boundary pokes past
// a remainder edge snapped onto it, the gap polygon between the two lies over reused triangles
// and its fill turns back over them (seam_zipper.cpp, fan_over_bulge, mends the cases a fan
// from the remainder triangle's third corner can); a snapped remainder triangle can turn over
// the same way. The frame stays manifold and within the bound, so neither the seam's conflicts
// nor the check see it, but the decoded frame has a pleat of three layers, and the next frame
// reuses it (session 15, `mccorpus blobs` at 48 voxels, frame 1 from a keyframe of 0: 78 of
// 96 fill triangles; the decoded frames of that sequence had up to 3.9% of their area facing
// away and 2-9% more area than their originals, tvmc-collision's up to 3.1%; spec/MATCHING.md
// "Folds"). The reused triangles across such a triangle's edges between reused vertices are
// dropped (those at its reused corners when it has no such edge), and the new frame's own
// triangles cover their place in the next plan.
std::vector<uint32_t> Planner::reused_under_folds(const Mesh& reused) const {
  std::unordered_map<uint64_t, uint32_t> by_edge;  // directed canonical edge -> reused triangle
  for (uint32_t i = 0; i < a_triangles_.size(); ++i)
    for (int k = 0; k < 3; ++k)
      by_edge.emplace(edge_key(a_triangles_[i][size_t(k)], a_triangles_[i][size_t((k + 1) % 3)]),
                      i);
  std::unordered_map<uint32_t, std::vector<uint32_t>> by_corner;  // filled when needed
  auto at = [&](uint32_t key) {
    return (key & kReusedBit) ? to_eigen(reused.positions[key & ~kReusedBit]) : T_.positions[key];
  };
  std::vector<uint32_t> hit;  // indices into a_triangles_
  Hint last;
  auto check = [&](const match::Tri& t) {
    const Vec3 p0 = at(t[0]), p1 = at(t[1]), p2 = at(t[2]);
    const Vec3 n = (p1 - p0).cross(p2 - p0);
    if (!(n.squaredNorm() > 0)) return;
    const auto& near = closest_from(*t_finder_, (p0 + p1 + p2) / 3.0, kExact, last);
    if (!(n.dot(T_.triangle_cross(near.triangle)) < 0)) return;
    bool across = false;
    for (int k = 0; k < 3; ++k) {
      const uint32_t x = t[size_t(k)], y = t[size_t((k + 1) % 3)];
      if (!(x & y & kReusedBit)) continue;
      if (auto it = by_edge.find(edge_key(y & ~kReusedBit, x & ~kReusedBit)); it != by_edge.end())
        hit.push_back(it->second), across = true;
    }
    if (across) return;
    if (by_corner.empty())
      for (uint32_t i = 0; i < a_triangles_.size(); ++i)
        for (uint32_t v : a_triangles_[i]) by_corner[v].push_back(i);
    for (uint32_t x : t)
      if (x & kReusedBit)
        if (auto it = by_corner.find(x & ~kReusedBit); it != by_corner.end())
          hit.insert(hit.end(), it->second.begin(), it->second.end());
  };
  for (const match::Tri& t : seam_.remainder)
    if ((t[0] | t[1] | t[2]) & kReusedBit) check(t);
  for (const match::Tri& t : seam_.fill) check(t);
  std::sort(hit.begin(), hit.end());
  hit.erase(std::unique(hit.begin(), hit.end()), hit.end());
  std::vector<uint32_t> out;
  for (uint32_t i : hit) out.push_back(a_origin_[i]);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// New-frame triangles the reused region covers: all corners within the cover tolerance of it
// and inside its footprint.
Status Planner::cover(const DecodedFrame& reused) {
  const Mesh& a = reused.mesh;
  in_b_.assign(T_.triangle_count(), 1);
  if (a.triangles.empty()) return Status();
  Surface A = match::surface_from_arrays(a.positions, a.triangles);
  MC_ASSIGN_OR_RETURN(match::ClosestPointFinder a_finder, match::ClosestPointFinder::build(A));
  a_finder_.emplace(std::move(a_finder));
  a_triangles_ = a.triangles;
  std::unordered_map<uint32_t, uint32_t> next;
  std::vector<uint8_t> all(A.triangle_count(), 1);
  boundary_next(A.triangles, all, false, next);
  std::unordered_set<uint64_t> boundary_edges;
  for (const auto& [p, q] : next) {
    boundary_edges.insert(edge_key(p, q));
    boundary_edges.insert(edge_key(q, p));
  }
  // Inside the reused region's footprint: the closest point is not on its boundary (a point
  // beside the region projects onto a boundary edge or corner).
  auto inside = [&](const Vec3& p, uint32_t triangle) {
    const match::Tri& t = A.triangles[triangle];
    const match::TriangleProjection pr =
        match::project_on_triangle(p, A.positions[t[0]], A.positions[t[1]], A.positions[t[2]]);
    if (pr.feature == 6) return true;
    if (pr.feature < 3) return !next.count(t[size_t(pr.feature)]);
    const int k = pr.feature - 3;
    return !boundary_edges.count(edge_key(t[size_t(k)], t[size_t((k + 1) % 3)]));
  };
  std::vector<uint8_t> covered(T_.vertex_count(), 0);
  island_targets_.clear();
  const double reach = kSplitReach * options_.max_error * diag_;
  for (uint32_t v = 0; v < T_.vertex_count(); ++v) {
    if (t_irregular_[v]) continue;
    const Vec3& p = T_.positions[v];
    const auto hit = a_finder_->closest(p);
    const bool in = inside(p, hit.triangle);
    covered[v] = hit.distance <= kCoverFactor * tol_ && in;
    if (!covered[v] && in && hit.distance <= reach && options_.reuse_splits)
      island_targets_.push_back({a_origin_[hit.triangle], p, hit.distance});
  }
  for (uint32_t f = 0; f < T_.triangle_count(); ++f) {
    const match::Tri& t = T_.triangles[f];
    if (covered[t[0]] && covered[t[1]] && covered[t[2]]) in_b_[f] = 0;
  }
  return Status();
}

// One fan of remainder triangles per vertex: where there are several, the whole one-ring goes
// back into the remainder. True if something changed.
bool Planner::clean_remainder() {
  bool changed = false;
  std::vector<uint32_t> tris;
  for (uint32_t v = 0; v < T_.vertex_count(); ++v) {
    tris.clear();
    bool any_out = false;
    for (uint32_t t : t_vt_.of(v)) {
      if (in_b_[t])
        tris.push_back(t);
      else
        any_out = true;
    }
    if (tris.size() < 2 || !any_out) continue;
    const std::vector<uint32_t> fan = fans_at(v, tris, T_.triangles);
    bool several = false;
    for (uint32_t f : fan) several |= f != fan[0];
    if (!several) continue;
    for (uint32_t t : t_vt_.of(v)) in_b_[t] = 1;
    changed = true;
  }
  return changed;
}

SeamInput Planner::seam_input(const DecodedFrame& reused) const {
  return SeamInput{reused.mesh, T_, t_vt_, in_b_, t_directed_, t_pinched_, [this](const Vec3& p) {
                     return a_triangles_[a_finder_->closest(p).triangle];
                   }};
}

void Planner::add_near(const Vec3& p, std::vector<uint32_t>& out) const {
  const Triangle& t = a_triangles_[a_finder_->closest(p).triangle];
  out.insert(out.end(), t.begin(), t.end());
}

// Remainder triangles and the seam as one mesh: new-frame vertices first use, then reused
// boundary vertices welded to their canonical index, at their decoded positions. The welds go
// by position (format 1.3) where the decoder's weld rule gives exactly these back, else as a
// weld attribute (encode_welded_remainder()).
Status Planner::encode_remainder(const DecodedFrame& reused) {
  Mesh rem;
  std::vector<uint32_t> weld;
  std::unordered_map<uint32_t, uint32_t> index;  // corner key -> remainder vertex
  auto vertex = [&](uint32_t key) {
    auto [it, inserted] = index.emplace(key, uint32_t(rem.positions.size()));
    if (inserted) {
      if (key & kReusedBit) {
        const uint32_t c = key & ~kReusedBit;
        rem.positions.push_back(reused.mesh.positions[c]);
        weld.push_back(c + 1);
      } else {
        rem.positions.push_back(frame_.positions[key]);
        weld.push_back(0);
      }
    }
    return it->second;
  };
  uint32_t remainder = 0;
  for (const match::Tri& t : seam_.remainder) {
    rem.triangles.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2])});
    ++remainder;
  }
  for (const match::Tri& t : seam_.fill)
    rem.triangles.push_back({vertex(t[0]), vertex(t[1]), vertex(t[2])});
  const size_t before_splits = rem.vertex_count();
  refine_seam(rem, weld, reused.mesh);
  stats_.seam_splits = uint32_t(rem.vertex_count() - before_splits);
  stats_.remainder_triangles = remainder;
  stats_.seam_triangles = uint32_t(rem.triangles.size() - remainder);
  plan_.remainder.clear();
  plan_.weld_radius = 0;
  plan_.weld_exceptions.clear();
  plan_.strip_triangles = 0;
  plan_.strip.clear();
  stats_.strip_triangles = 0;
  plan_.derived_fill = derive_fill(rem, weld, reused.mesh);
  stats_.derived_fill = plan_.derived_fill;
  if (rem.triangles.empty()) return Status();
  // At the stream's qp over the remainder's own bounding box: a finer step than the keyframe's
  // where the remainder is small. (Coding it at the stream's step instead saved 0.5% on
  // static/rigid frames 0-7 and cost tvmc-collision 1.909x -> 1.847x: the coarser remainder
  // vertices spend the error budget, and more plans fail the check.)
  MC_ASSIGN_OR_RETURN(WeldedRemainder coded,
                      encode_welded_remainder(rem, weld, reused.mesh, step_, settings_));
  plan_.remainder = std::move(coded.bytes);
  plan_.weld_radius = coded.weld_radius;
  plan_.weld_exceptions = std::move(coded.weld_exceptions);
  if (options_.coded_strip) MC_RETURN_IF_ERROR(code_strip(rem, weld, reused.mesh));
  return Status();
}

namespace {

constexpr int kStripAttempts = 3;  // codings of the strip, each with fewer ambiguous points

// The remainder made of `triangles` (corners into `rem`) alone: the points they use, in the order
// they first use them, with their weld values.
void keep_used(const Mesh& rem, std::span<const uint32_t> weld, std::vector<Triangle> triangles,
               Mesh& kept, std::vector<uint32_t>& kept_weld) {
  kept = Mesh();
  kept_weld.clear();
  std::vector<uint32_t> index(rem.vertex_count(), UINT32_MAX);
  for (Triangle& t : triangles)
    for (uint32_t& v : t) {
      if (index[v] == UINT32_MAX) {
        index[v] = uint32_t(kept.positions.size());
        kept.positions.push_back(rem.positions[v]);
        kept_weld.push_back(weld[v]);
      }
      v = index[v];
    }
  kept.triangles = std::move(triangles);
}

// A payload's bytes for a remainder's fields, near enough to choose between two codings.
size_t remainder_field_bytes(const PredictedFrame& f) {
  return f.remainder.size() + f.strip.size() + 4 * f.weld_exceptions.size() +
         (f.strip_triangles != 0 ? 6 : 0);
}

// Each point's index among `points` when exactly one of them lies within `radius` of it and no
// other point claims that one (UINT32_MAX otherwise), by a hash grid of cell `radius`.
std::vector<uint32_t> unique_points_near(std::span<const Vec3f> from, std::span<const Vec3f> points,
                                         double radius) {
  auto cell = [&](const Vec3f& p, int a) {  // clamped: far cells may share a key, not overflow
    return int64_t(std::clamp(std::floor(double(p[size_t(a)]) / radius), -1e15, 1e15));
  };
  auto cell_key = [](int64_t x, int64_t y, int64_t z) {
    return uint64_t(x & 0x1FFFFF) << 42 | uint64_t(y & 0x1FFFFF) << 21 | uint64_t(z & 0x1FFFFF);
  };
  std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
  for (uint32_t i = 0; i < points.size(); ++i)
    grid[cell_key(cell(points[i], 0), cell(points[i], 1), cell(points[i], 2))].push_back(i);
  std::vector<uint32_t> out(from.size(), UINT32_MAX), claims(points.size(), 0);
  for (size_t v = 0; v < from.size(); ++v) {
    const Vec3f& p = from[v];
    uint32_t found = UINT32_MAX, hits = 0;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz) {
          auto it = grid.find(cell_key(cell(p, 0) + dx, cell(p, 1) + dy, cell(p, 2) + dz));
          if (it == grid.end()) continue;
          for (uint32_t i : it->second) {
            double d2 = 0.0;
            for (int a = 0; a < 3; ++a) {
              const double d = double(points[i][size_t(a)]) - double(p[size_t(a)]);
              d2 += d * d;
            }
            if (d2 <= radius * radius) {
              found = i;
              ++hits;
            }
          }
        }
    if (hits == 1) {
      out[v] = found;
      ++claims[found];
    }
  }
  for (uint32_t& i : out)
    if (i != UINT32_MAX && claims[i] != 1) i = UINT32_MAX;
  return out;
}

}  // namespace

// The coded strip (format 1.5, codec/seam_strip.h): the remainder triangles with a welded
// corner whose other corners all lie on a triangle without one are coded as references to the
// decoded frame's vertices, and Draco codes the rest, so the strip's welded points drop out of
// the Draco mesh. Taken when it makes the payload smaller; the new corners are found among the
// decoded points by position (each must have exactly one decoded point within a quantization
// step), and the strip triangles at a point that is ambiguous go back into Draco.
Status Planner::code_strip(const Mesh& rem, std::span<const uint32_t> weld, const Mesh& reused) {
  std::vector<uint8_t> on_core(rem.vertex_count(), 0), in_draco(rem.triangle_count(), 0);
  auto welded = [&](const Triangle& t) { return weld[t[0]] || weld[t[1]] || weld[t[2]]; };
  for (size_t f = 0; f < rem.triangle_count(); ++f) {
    const Triangle& t = rem.triangles[f];
    if (!welded(t)) {
      in_draco[f] = 1;
      for (uint32_t v : t) on_core[v] = 1;
    }
  }
  for (size_t f = 0; f < rem.triangle_count(); ++f)
    for (uint32_t v : rem.triangles[f])
      if (weld[v] == 0 && !on_core[v]) in_draco[f] = 1;
  // Where Draco splits a point (a vertex the core pinches) or two points quantize together, the
  // strip triangles at that point go back into Draco, and the core is coded again.
  for (int attempt = 0; attempt < kStripAttempts; ++attempt) {
    std::vector<uint32_t> unmapped;
    MC_RETURN_IF_ERROR(try_strip(rem, weld, reused, in_draco, unmapped));
    if (unmapped.empty()) return Status();
    std::vector<uint8_t> back(rem.vertex_count(), 0);
    for (uint32_t v : unmapped) back[v] = 1;
    for (size_t f = 0; f < rem.triangle_count(); ++f)
      for (uint32_t v : rem.triangles[f])
        if (back[v]) in_draco[f] = 1;
  }
  return Status();
}

Status Planner::try_strip(const Mesh& rem, std::span<const uint32_t> weld, const Mesh& reused,
                          std::span<const uint8_t> in_draco, std::vector<uint32_t>& unmapped) {
  std::vector<Triangle> strip, in_core;
  for (size_t f = 0; f < rem.triangle_count(); ++f)
    (in_draco[f] ? in_core : strip).push_back(rem.triangles[f]);
  if (strip.empty()) return Status();
  Mesh core;
  std::vector<uint32_t> core_weld;
  keep_used(rem, weld, std::move(in_core), core, core_weld);
  PredictedFrame trial;
  if (!core.triangles.empty()) {
    MC_ASSIGN_OR_RETURN(WeldedRemainder coded,
                        encode_welded_remainder(core, core_weld, reused, step_, settings_));
    trial.remainder = std::move(coded.bytes);
    trial.weld_radius = coded.weld_radius;
    trial.weld_exceptions = std::move(coded.weld_exceptions);
  }
  auto decoded = output_remainder(trial, reused, step_, uint64_t(1) << 28);
  if (!decoded.ok()) return Status();  // the whole remainder stays in Draco
  // The decoded new point of each core vertex the strip uses, within the core's quantization.
  std::vector<uint32_t> needed;
  std::vector<Vec3f> needed_at;
  std::vector<uint32_t> needed_slot(rem.vertex_count(), UINT32_MAX);
  for (const Triangle& t : strip)
    for (uint32_t v : t)
      if (weld[v] == 0 && needed_slot[v] == UINT32_MAX) {
        needed_slot[v] = uint32_t(needed.size());
        needed.push_back(v);
        needed_at.push_back(rem.positions[v]);
      }
  // Draco quantizes the core over its own box, at the residual step's rule (residual_step()).
  const double radius = std::max(residual_step(core, settings_.quantization_bits), 1e-6 * diag_);
  const std::vector<uint32_t> point = unique_points_near(needed_at, decoded->new_positions, radius);
  for (size_t k = 0; k < point.size(); ++k)
    if (point[k] == UINT32_MAX) unmapped.push_back(needed[k]);
  if (!unmapped.empty()) return Status();
  const uint32_t n_reused = uint32_t(reused.vertex_count());
  std::vector<Triangle> strip_out;
  strip_out.reserve(strip.size());
  for (const Triangle& t : strip) {
    Triangle o;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = t[size_t(k)];
      o[size_t(k)] = weld[v] != 0 ? weld[v] - 1 : n_reused + point[needed_slot[v]];
    }
    strip_out.push_back(o);
  }
  const StripRegion region{uint32_t(n_reused + decoded->new_positions.size()),
                           decoded->reused_boundary, decoded->triangles};
  auto coded = encode_strip(region, strip_out);
  if (!coded.ok()) return Status();
  trial.strip_triangles = uint32_t(coded->triangles.size());
  trial.strip = std::move(coded->bytes);
  if (remainder_field_bytes(trial) >= remainder_field_bytes(plan_)) return Status();
  plan_.remainder = std::move(trial.remainder);
  plan_.weld_radius = trial.weld_radius;
  plan_.weld_exceptions = std::move(trial.weld_exceptions);
  plan_.strip_triangles = trial.strip_triangles;
  plan_.strip = std::move(trial.strip);
  stats_.strip_triangles = trial.strip_triangles;
  return Status();
}

// The fill triangles (all three corners welded) that the decoder derives by the fill rule
// (format 1.4, codec/seam_fill.h) are left out of the coded remainder when the rule gives back
// exactly them from the rest. The seam refinement may have split some of them, which changes
// the polygons the rule sees; where it then cuts them otherwise, the fill stays coded. Returns
// whether `rem` and `weld` lost their fill (false without a fill).
bool Planner::derive_fill(Mesh& rem, std::vector<uint32_t>& weld, const Mesh& reused) const {
  auto welded = [&](const Triangle& t) { return weld[t[0]] && weld[t[1]] && weld[t[2]]; };
  auto rotated = [](Triangle t) {
    while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
    return t;
  };
  std::vector<Triangle> coded, fill;
  for (const Triangle& t : rem.triangles) {
    if (welded(t))
      fill.push_back(rotated({weld[t[0]] - 1, weld[t[1]] - 1, weld[t[2]] - 1}));
    else
      coded.push_back(t);
  }
  if (fill.empty()) return false;  // nothing to derive: the payload stays readable by 1.3
  std::vector<ReusedEdge> between;
  for (const Triangle& t : coded)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (weld[a] && weld[b] && weld[a] != weld[b]) between.push_back({weld[a] - 1, weld[b] - 1});
    }
  SeamFill derived = fill_seam_gaps(reused, between);
  if (!derived.status.ok()) return false;
  for (Triangle& t : derived.triangles) t = rotated(t);
  std::sort(fill.begin(), fill.end());
  std::sort(derived.triangles.begin(), derived.triangles.end());
  if (derived.triangles != fill) return false;
  Mesh kept;
  std::vector<uint32_t> kept_weld;
  keep_used(rem, weld, std::move(coded), kept, kept_weld);
  rem = std::move(kept);
  weld = std::move(kept_weld);
  return true;
}

// Seam refinement. The seam's triangles (the fill, and remainder triangles with snapped
// corners) have their corners on the surface but can span a stretch of high curvature: on
// tvmc-collision where the blobs merge, triangles two grid edges long whose middles lie 1.6% of
// the diagonal off the new frame, while every reused triangle is within the bound. Dropping
// reuse there only moves the seam one vertex along the same stretch. Such a triangle is split
// instead, with a new vertex on the new frame: at the middle of its longest edge that no reused
// triangle has (both triangles on the edge are split), else at its centroid; the new vertex is
// the new frame's closest point to that place. The remainder is coded with its new vertices as
// any other (the weld rule and its exceptions see them as new), and the reused region is not
// touched, so the seam stays closed. A split triangle's parts are checked again, up to
// kSeamSplitPasses times.
constexpr int kSeamSplitPasses = 6;
constexpr double kSeamSplitFraction = 0.95;  // of the bound

void Planner::refine_seam(Mesh& rem, std::vector<uint32_t>& weld, const Mesh& reused) const {
  const double limit = kSeamSplitFraction * options_.max_error * diag_;
  std::unordered_set<uint64_t> reused_edges;
  for (const Triangle& t : reused.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      reused_edges.insert(edge_key(std::min(a, b), std::max(a, b)));
    }
  auto pos = [&](uint32_t v) { return to_eigen(rem.positions[v]); };
  // An edge of the remainder that a reused triangle has too (between two welded corners).
  auto is_reused_edge = [&](uint32_t a, uint32_t b) {
    if (weld[a] == 0 || weld[b] == 0) return false;
    const uint32_t ca = weld[a] - 1, cb = weld[b] - 1;
    return reused_edges.count(edge_key(std::min(ca, cb), std::max(ca, cb))) != 0;
  };
  auto add_vertex = [&](const Vec3& near) {
    const Vec3 p = t_finder_->closest(near).point;
    rem.positions.push_back({float(p[0]), float(p[1]), float(p[2])});
    weld.push_back(0);
    return uint32_t(rem.positions.size() - 1);
  };
  // Per triangle: a seam triangle (a welded corner), or a part of a split one.
  std::vector<uint8_t> seam(rem.triangles.size());
  for (size_t f = 0; f < rem.triangles.size(); ++f) {
    const Triangle& t = rem.triangles[f];
    seam[f] = weld[t[0]] != 0 || weld[t[1]] != 0 || weld[t[2]] != 0;
  }
  const int threads = thread_count(options_.match.threads);
  for (int pass = 0; pass < kSeamSplitPasses; ++pass) {
    // Which seam triangles are off the surface (the new frame's own triangles are not tested),
    // in parallel; the splits below are then made in triangle order.
    std::vector<uint8_t> far(rem.triangles.size(), 0);
    parallel_ranges(
        rem.triangles.size(), threads,
        [&](size_t begin, size_t end) {
          Hint last;
          for (size_t f = begin; f < end; ++f) {
            const Triangle& t = rem.triangles[f];
            far[f] = seam[f] && !(measure_triangle(pos(t[0]), pos(t[1]), pos(t[2]), *t_finder_,
                                                   kSeamGrid, refine_above(), limit, last)
                                      .distance <= limit);
          }
        },
        64);
    std::vector<uint64_t> split_edges;  // undirected keys
    std::vector<uint32_t> split_centroids;
    for (uint32_t f = 0; f < rem.triangles.size(); ++f) {
      const Triangle& t = rem.triangles[f];
      if (!far[f]) continue;
      int best = -1;
      double best_len = 0;
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
        const double len = (pos(a) - pos(b)).squaredNorm();
        if (!is_reused_edge(a, b) && len > best_len) best = k, best_len = len;
      }
      if (best < 0) {
        split_centroids.push_back(f);
        continue;
      }
      const uint32_t a = t[size_t(best)], b = t[size_t((best + 1) % 3)];
      split_edges.push_back(edge_key(std::min(a, b), std::max(a, b)));
    }
    if (split_edges.empty() && split_centroids.empty()) return;
    for (uint32_t f : split_centroids) {
      const Triangle t = rem.triangles[f];
      const uint32_t m = add_vertex((pos(t[0]) + pos(t[1]) + pos(t[2])) / 3.0);
      rem.triangles[f] = {t[0], t[1], m};
      rem.triangles.push_back({t[1], t[2], m});
      rem.triangles.push_back({t[2], t[0], m});
      seam.resize(rem.triangles.size(), 1);
    }
    std::sort(split_edges.begin(), split_edges.end());
    split_edges.erase(std::unique(split_edges.begin(), split_edges.end()), split_edges.end());
    // Each directed edge's triangle, kept up to date through the splits.
    std::unordered_map<uint64_t, uint32_t> edge_triangle;
    auto note_edges = [&](uint32_t f) {
      const Triangle& t = rem.triangles[f];
      for (int k = 0; k < 3; ++k) edge_triangle[edge_key(t[size_t(k)], t[size_t((k + 1) % 3)])] = f;
    };
    for (uint32_t f = 0; f < rem.triangles.size(); ++f) note_edges(f);
    for (uint64_t e : split_edges) {
      const uint32_t a = uint32_t(e >> 32), b = uint32_t(e & 0xffffffffu);
      const uint32_t m = add_vertex((pos(a) + pos(b)) / 2.0);
      for (const uint64_t directed : {edge_key(a, b), edge_key(b, a)}) {
        auto it = edge_triangle.find(directed);
        if (it == edge_triangle.end()) continue;  // an open edge: one side only
        const uint32_t f = it->second;
        edge_triangle.erase(it);
        const uint32_t x = uint32_t(directed >> 32), y = uint32_t(directed & 0xffffffffu);
        const Triangle t = rem.triangles[f];
        const uint32_t z = t[0] != x && t[0] != y ? t[0] : t[1] != x && t[1] != y ? t[1] : t[2];
        rem.triangles[f] = {x, m, z};
        rem.triangles.push_back({m, y, z});
        seam[f] = 1;
        seam.push_back(1);
        note_edges(f);
        note_edges(uint32_t(rem.triangles.size() - 1));
      }
    }
  }
}

// The places where the decoded frame and the new frame are more than `fraction` x the bound
// apart, from either side, as far_places() reports them.
StatusOr<Planner::FarPlaces> Planner::far_places(const DecodedFrame& decoded,
                                                 double fraction) const {
  const double limit = fraction * options_.max_error * diag_;
  const double reach = kSplitReach * options_.max_error * diag_;
  const uint32_t region_n = region_vertex_count();
  const uint32_t region_triangles = uint32_t(a_triangles_.size());
  const bool splits = options_.reuse_splits;
  const Surface D = match::surface_from_arrays(decoded.mesh.positions, decoded.mesh.triangles);
  FarPlaces far;
  auto add_reused = [&](const match::Tri& t, bool split) {
    for (uint32_t v : t)
      if (v < region_n) {
        far.reused.push_back(v);
        if (!split) far.unsplit.push_back(v);
      }
  };
  // The fine grid on every triangle: the sampled check finds places between the coarse
  // grid's points of a reused triangle (tvmc-collision: 1.3e-3 inside a triangle whose
  // corners, edge midpoints and centroid are within the bound), and a place it finds but
  // this search does not is never dropped. Measured in parallel, collected in order.
  std::vector<TrianglePeak> peak(D.triangle_count());
  parallel_ranges(
      D.triangle_count(), thread_count(options_.match.threads),
      [&](size_t begin, size_t end) {
        Hint last;
        for (size_t f = begin; f < end; ++f) {
          const match::Tri& t = D.triangles[f];
          peak[f] = measure_triangle(D.positions[t[0]], D.positions[t[1]], D.positions[t[2]],
                                     *t_finder_, kSeamGrid, refine_above(), limit, last);
        }
      },
      64);
  for (uint32_t f = 0; f < D.triangle_count(); ++f) {
    const match::Tri& t = D.triangles[f];
    if (!(peak[f].distance > limit)) continue;
    if (f < region_triangles) {  // a reused triangle
      const bool split = splits && peak[f].distance <= reach;
      if (split)
        far.splits.push_back(
            {a_origin_[f], t_finder_->closest(peak[f].point).point, peak[f].distance});
      add_reused(t, split);
    } else if (t[0] < region_n || t[1] < region_n || t[2] < region_n) {
      add_reused(t, false);
    } else {  // a part of a split seam triangle: the reuse nearest to it
      const size_t before = far.reused.size();
      add_near((D.positions[t[0]] + D.positions[t[1]] + D.positions[t[2]]) / 3.0, far.reused);
      far.unsplit.insert(far.unsplit.end(), far.reused.begin() + ptrdiff_t(before),
                         far.reused.end());
    }
  }
  MC_ASSIGN_OR_RETURN(match::ClosestPointFinder d_finder, match::ClosestPointFinder::build(D));
  auto check = [&](const Vec3& p) {
    const auto hit = d_finder.closest(p);
    if (!(hit.distance > limit)) return;
    const bool split = splits && hit.triangle < region_triangles && hit.distance <= reach;
    if (split) far.splits.push_back({a_origin_[hit.triangle], p, hit.distance});
    add_reused(D.triangles[hit.triangle], split);
  };
  for (uint32_t v = 0; v < T_.vertex_count(); ++v) check(T_.positions[v]);
  // The new frame's triangles on the check's grids (largest_grid_distance()): a place the
  // check measures between a triangle's corners and centroid must be found here too, or its
  // reuse is never dropped and the next round measures it again (tvmc-collision frame 55 of
  // a chain from 49: the same 9.74e-4 in two rounds, then the broad rule dropped a third of
  // the reuse).
  Hint last_on_d;
  for (uint32_t f = 0; f < T_.triangle_count(); ++f) {
    const match::Tri& t = T_.triangles[f];
    const Vec3 &a = T_.positions[t[0]], &b = T_.positions[t[1]], &c = T_.positions[t[2]];
    const TrianglePeak pk =
        measure_triangle(a, b, c, d_finder, kGrid, refine_above(), limit, last_on_d);
    if (pk.distance <= limit) continue;
    check(pk.point);
    for_grid_points(a, b, c, kSeamGrid, check);
  }
  for (std::vector<uint32_t>* list : {&far.reused, &far.unsplit}) {
    std::sort(list->begin(), list->end());
    list->erase(std::unique(list->begin(), list->end()), list->end());
  }
  return far;
}

bool Planner::tighten_around(std::span<const uint32_t> canonical) {
  bool changed = false;
  for (uint32_t c : canonical) {
    const uint32_t v = reference_vertex(c);
    for (uint32_t t : r_vt_.of(v))
      for (uint32_t w : R_.triangles[t])
        if (!tight_[w]) tight_[w] = 1, changed = true;
  }
  return changed;
}

match::UnionFind Planner::vertex_connected(std::span<const uint32_t> labels) const {
  match::UnionFind uf(R_.triangle_count());
  for (uint32_t v = 0; v < R_.vertex_count(); ++v) {
    uint32_t first = kNone;
    for (uint32_t t : r_vt_.of(v))
      if (labels.empty() || labels[t]) {
        if (first == kNone)
          first = t;
        else
          uf.unite(first, t);
      }
  }
  return uf;
}

void Planner::drop_around(std::span<const uint32_t> canonical, bool whole_components) {
  std::vector<uint32_t> ref_vertices;
  for (uint32_t c : canonical) ref_vertices.push_back(reference_vertex(c));
  if (whole_components) {
    match::UnionFind uf = vertex_connected(plan_.labels);
    std::vector<uint8_t> drop(R_.triangle_count(), 0);
    for (uint32_t v : ref_vertices)
      for (uint32_t t : r_vt_.of(v))
        if (plan_.labels[t]) drop[uf.find(t)] = 1;
    for (uint32_t f = 0; f < plan_.labels.size(); ++f)
      if (plan_.labels[f] && drop[uf.find(f)]) plan_.labels[f] = 0, ++stats_.dropped_seam;
    return;
  }
  drop_rings(std::move(ref_vertices), 1);
}

void Planner::drop_rings(std::vector<uint32_t> ref_vertices, int rings) {
  std::vector<uint8_t> in(R_.vertex_count(), 0);
  for (uint32_t v : ref_vertices) in[v] = 1;
  for (int ring = 1; ring < rings; ++ring) {
    const size_t n = ref_vertices.size();
    for (size_t i = 0; i < n; ++i)
      for (uint32_t t : r_vt_.of(ref_vertices[i]))
        for (uint32_t w : R_.triangles[t])
          if (!in[w]) in[w] = 1, ref_vertices.push_back(w);
  }
  for (uint32_t v : ref_vertices)
    for (uint32_t t : r_vt_.of(v))
      if (plan_.labels[t]) plan_.labels[t] = 0, ++stats_.dropped_seam;
}

// A place over the bound that comes back after its reuse was dropped is where the seam
// crosses a stretch it cannot join within the bound (on tvmc-collision, snapped seam
// triangles across the high curvature where the blobs merge: corners on the surface, middles
// 1.6% of the diagonal off it); dropping one ring each round moves the seam one vertex along
// and meets the same stretch again until the rounds run out. So a far vertex within
// kRecurringEdges mean edge lengths of an earlier drop of the same plan loses twice as many
// rings as that drop did (1, 2, 4, ... up to kMaxDropRings).
constexpr double kRecurringEdges = 3.0;
constexpr int kMaxDropRings = 16;

void Planner::drop_far(std::span<const uint32_t> canonical) {
  const double near2 = (kRecurringEdges * edge_length_) * (kRecurringEdges * edge_length_);
  std::map<int, std::vector<uint32_t>> by_rings;
  std::vector<FarDrop> now;
  for (uint32_t c : canonical) {
    const uint32_t v = reference_vertex(c);
    const Vec3& p = R_.positions[v];
    int rings = 1;
    for (const FarDrop& d : far_drops_)
      if ((d.at - p).squaredNorm() <= near2)
        rings = std::max(rings, std::min(2 * d.rings, kMaxDropRings));
    by_rings[rings].push_back(v);
    now.push_back({p, rings});
  }
  for (auto& [rings, vertices] : by_rings) drop_rings(std::move(vertices), rings);
  far_drops_.insert(far_drops_.end(), now.begin(), now.end());
}

// A region of a component and the triangle its flood starts from.
struct Region {
  std::vector<uint32_t> triangles;  // ascending
  uint32_t seed = 0;
};

// Splits triangles (one component, ascending) into regions of about `target` triangles, cut as
// the decoder cuts them again (codec/region_flood.h): farthest-point seed vertices, each
// seed's first triangle of the component, and a flood from those triangles (in ascending
// order) over the component's triangles, which reaches all of them (they share vertices). (Before
// the flood, each vertex went to its geodesically nearest seed by a multi-source Dijkstra and each
// triangle to the region of most of its corners, which the decoder could not cut as cheaply:
// spec/MATCHING.md "Regions the decoder cuts".)
std::vector<Region> split_regions(const Surface& s, std::span<const uint32_t> tris,
                                  uint32_t target) {
  const size_t count = std::max<size_t>(1, (tris.size() + target / 2) / target);
  std::vector<uint32_t> vertices;
  for (uint32_t f : tris)
    vertices.insert(vertices.end(), s.triangles[f].begin(), s.triangles[f].end());
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  if (count < 2 || vertices.empty())
    return {Region{std::vector<uint32_t>(tris.begin(), tris.end()), tris.empty() ? 0 : tris[0]}};
  std::vector<double> nearest(s.vertex_count());  // squared distance to the closest seed
  std::vector<uint32_t> seeds{vertices[0]};
  for (uint32_t v : vertices) nearest[v] = (s.positions[v] - s.positions[seeds[0]]).squaredNorm();
  while (seeds.size() < count) {
    uint32_t far = vertices[0];
    for (uint32_t v : vertices)
      if (nearest[v] > nearest[far]) far = v;
    seeds.push_back(far);
    for (uint32_t v : vertices)
      nearest[v] = std::min(nearest[v], (s.positions[v] - s.positions[far]).squaredNorm());
  }
  std::vector<uint32_t> first(s.vertex_count(), kNone);  // a vertex's first triangle
  std::vector<uint32_t> in(s.triangle_count(), 0);
  for (uint32_t f : tris) {
    in[f] = 1;
    for (uint32_t v : s.triangles[f]) first[v] = std::min(first[v], f);
  }
  std::vector<RegionSeed> flood_seeds;
  for (uint32_t j = 0; j < seeds.size(); ++j) {
    const bool taken =
        std::any_of(flood_seeds.begin(), flood_seeds.end(),
                    [&](const RegionSeed& x) { return x.triangle == first[seeds[j]]; });
    if (!taken) flood_seeds.push_back({first[seeds[j]], j + 1});
  }
  std::sort(flood_seeds.begin(), flood_seeds.end(),
            [](const RegionSeed& a, const RegionSeed& b) { return a.triangle < b.triangle; });
  const std::vector<uint32_t> labels = flood_labels(s.triangles, s.vertex_count(), in, flood_seeds);
  std::vector<Region> regions(seeds.size());
  for (uint32_t f : tris) regions[labels[f] - 1].triangles.push_back(f);
  for (uint32_t j = 0; j < seeds.size(); ++j) regions[j].seed = first[seeds[j]];
  std::erase_if(regions, [](const Region& r) { return r.triangles.empty(); });
  return regions;
}

// The motions of a component's regions, made to agree where they meet (thesis ch. 7, "ICP
// modification": a soft constraint for the placement in R^3 in terms of the adjacent patches).
// Point-to-plane ICP leaves a region free to slide along a surface that is curved alike
// everywhere (a blob), so regions aligned one by one part at their borders, and the reused
// triangles there, whose corners move with another region's motion, stretch or fold (blobs48
// frames 0-5: folds dropped 3,196 reused triangles, 45% of all the reuse the plans dropped). So
// each region is aligned on its own from the component's motion, then kBorderPasses times
// again from its last motion with a soft constraint (IcpConstraint, weight kBorderWeight per
// vertex against ICP's unit weight per pair) that pulls each of its border vertices towards the
// mean of where the other regions at that vertex put it, moved along the vertex's tangent plane
// only: the sliding is what point-to-plane leaves free, while the position along the normal
// stays the region's own fit (pulled along the normal too, the regions fitted the surface
// worse: tvmc-collision's RMS rose by a sixth). A pass reads the motions of the pass before
// (Jacobi), so the order of the regions does not matter. spec/MATCHING.md "Regions that agree
// at their borders" has the measurements.
constexpr int kBorderPasses = 3;
constexpr double kBorderWeight = 0.5;

std::vector<match::RigidTransform> agreeing_region_motions(
    const Surface& reference, std::span<const Vec3d> normals, const match::IcpTarget& target,
    std::span<const std::vector<uint32_t>> regions, const match::RigidTransform& start,
    const match::IcpOptions& icp) {
  std::vector<Surface> meshes;
  for (const std::vector<uint32_t>& r : regions)
    meshes.push_back(match::local_patch(reference, r).mesh);
  std::vector<match::RigidTransform> motions(regions.size(), start);
  for (size_t r = 0; r < regions.size(); ++r) {
    auto fit = match::icp_align(meshes[r], target, start, icp);
    if (fit.ok()) motions[r] = fit->transform;
  }
  // (vertex, region) for every distinct vertex of every region, by vertex.
  std::vector<std::pair<uint32_t, uint32_t>> at;
  for (uint32_t r = 0; r < regions.size(); ++r)
    for (uint32_t f : regions[r])
      for (uint32_t v : reference.triangles[f]) at.emplace_back(v, r);
  std::sort(at.begin(), at.end());
  at.erase(std::unique(at.begin(), at.end()), at.end());
  // Per region its border vertices, each with the other regions there.
  struct Border {
    uint32_t vertex;
    std::vector<uint32_t> others;
  };
  std::vector<std::vector<Border>> borders(regions.size());
  for (size_t i = 0; i < at.size();) {
    size_t j = i;
    while (j < at.size() && at[j].first == at[i].first) ++j;
    for (size_t k = i; j - i > 1 && k < j; ++k) {
      Border b{at[k].first, {}};
      for (size_t o = i; o < j; ++o)
        if (o != k) b.others.push_back(at[o].second);
      borders[at[k].second].push_back(std::move(b));
    }
    i = j;
  }
  for (int pass = 0; pass < kBorderPasses; ++pass) {
    std::vector<match::RigidTransform> next = motions;
    for (size_t r = 0; r < regions.size(); ++r) {
      if (borders[r].empty()) continue;
      match::IcpConstraint c;
      c.weight = kBorderWeight;
      for (const Border& b : borders[r]) {
        const Vec3& p = reference.positions[b.vertex];
        Vec3 mean = Vec3::Zero();
        for (uint32_t o : b.others) mean += motions[o].apply(p);
        mean /= double(b.others.size());
        const Vec3 own = motions[r].apply(p);
        const Vec3 n = (motions[r].rotation * to_eigen(normals[b.vertex])).normalized();
        c.source_points.push_back(p);
        c.target_points.push_back(mean - n * (mean - own).dot(n));
      }
      auto fit = match::icp_align(meshes[r], target, motions[r], icp, &c);
      if (fit.ok()) next[r] = fit->transform;
    }
    motions = std::move(next);
  }
  return motions;
}

// Whole connected components of the reference, each aligned rigidly to the new frame by
// point-to-plane ICP from the identity (thesis Algorithm 3, eq. 4.2; matcher/icp.h). A
// component's vertices land at the closest points of the new frame to their moved positions,
// unless the surface there faces the other way. Consecutive frames of a cache mostly move a
// little: a component that moved (nearly) rigidly is then reused whole, with no seam at all.
// A component that one motion does not fit (ICP's point-to-plane RMS above the tolerance:
// blobs that deform, merge or part; a re-tessellated rigid shape stays at 1-2e-4 of the
// diagonal, under it, and splitting it would cost residuals) is split into regions of about
// kRegionTriangles triangles, each aligned by ICP from the component's motion with a small
// point-to-point term against tangential sliding and a soft constraint to agree with its
// neighbours (agreeing_region_motions()): a piecewise rigid motion whose regions share their
// border vertices, so again no seam between them.
constexpr uint32_t kRegionTriangles = 300;

// The non-rigid fit solves for 3 unknowns a vertex (a sparse Cholesky factorization): larger
// components keep their rigid images, so that its memory stays bounded.
constexpr size_t kMaxFittedVertices = 100000;

// Whether the triangles `tris` of `s` use few enough vertices for the non-rigid fit.
bool under_fit_cap(const Surface& s, std::span<const uint32_t> tris) {
  std::vector<uint32_t> used;
  used.reserve(3 * tris.size());
  for (uint32_t f : tris) used.insert(used.end(), s.triangles[f].begin(), s.triangles[f].end());
  std::sort(used.begin(), used.end());
  return size_t(std::unique(used.begin(), used.end()) - used.begin()) <= kMaxFittedVertices;
}

std::shared_ptr<const DeformedImages> Planner::fit_deformation(
    std::span<const uint32_t> tris, std::span<const std::vector<uint32_t>> parts,
    std::span<const match::RigidTransform> motions) const {
  if (!under_fit_cap(R_, tris)) return nullptr;
  const match::Patch local = match::local_patch(R_, tris);
  auto images = std::make_shared<DeformedImages>();
  images->to_local.assign(R_.vertex_count(), kNone);
  for (uint32_t l = 0; l < local.vertex_ids.size(); ++l) images->to_local[local.vertex_ids[l]] = l;
  std::vector<Vec3> start(local.vertex_ids.size(), Vec3::Zero());
  std::vector<uint32_t> count(local.vertex_ids.size(), 0);
  std::vector<uint32_t> last(local.vertex_ids.size(), kNone);  // the last part that moved it
  for (uint32_t r = 0; r < parts.size(); ++r)
    for (uint32_t f : parts[r])
      for (uint32_t v : R_.triangles[f]) {
        const uint32_t l = images->to_local[v];
        if (last[l] == r) continue;
        last[l] = r;
        start[l] += motions[r].apply(R_.positions[v]);
        ++count[l];
      }
  for (size_t l = 0; l < start.size(); ++l)
    if (count[l]) start[l] /= double(count[l]);
  match::Surface fitted = local.mesh;
  fitted.positions = match::nonrigid_fit(local.mesh, start, T_, *t_finder_);
  images->normals = match::vertex_normals(fitted);
  images->positions = std::move(fitted.positions);
  return images;
}

std::vector<PatchInfo> Planner::component_patches(bool deformed, bool* deforming) const {
  match::UnionFind uf = vertex_connected({});
  std::map<uint32_t, std::vector<uint32_t>> components;  // root -> triangles, ascending
  for (uint32_t f = 0; f < R_.triangle_count(); ++f) components[uf.find(f)].push_back(f);
  std::vector<PatchInfo> out;
  // A patch moved by m; its vertices land at the closest points of the new frame to where m
  // (or, given `images`, the component's non-rigid fit) puts them, unless the surface there
  // faces the other way.
  auto add = [&](std::vector<uint32_t> tris, uint32_t seed, const match::RigidTransform& m,
                 std::shared_ptr<const DeformedImages> images) {
    PatchInfo info;
    info.rotation = m.rotation;
    info.translation = m.translation;
    info.source_triangles = std::move(tris);
    info.seed = seed;
    if (images) {
      info.image = [this, images](uint32_t v) -> std::optional<Vec3> {
        const uint32_t l = images->to_local[v];
        if (l == kNone) return std::nullopt;
        const auto hit = t_finder_->closest(images->positions[l]);
        if (!(T_.triangle_cross(hit.triangle).dot(images->normals[l]) > 0)) return std::nullopt;
        return hit.point;
      };
    } else {
      info.image = [this, m](uint32_t v) -> std::optional<Vec3> {
        const Vec3 moved = m.apply(R_.positions[v]);
        const auto hit = t_finder_->closest(moved);
        if (!(T_.triangle_cross(hit.triangle).dot(m.rotation * to_eigen(normals_[v])) > 0))
          return std::nullopt;
        return hit.point;
      };
    }
    out.push_back(std::move(info));
  };
  if (deforming) *deforming = false;
  match::IcpOptions icp;
  icp.max_source_points = 2000;
  for (auto& [root, tris] : components) {
    if (tris.size() < options_.min_component_triangles) continue;
    auto fit =
        match::icp_align(match::local_patch(R_, tris).mesh, *t_icp_, match::RigidTransform(), icp);
    if (!fit.ok()) continue;  // e.g. no pair survived the rejection: not this component
    if (fit->rms <= tol_) {
      const uint32_t seed = tris[0];
      add(std::move(tris), seed, fit->transform, nullptr);
      continue;
    }
    // A second plan with non-rigid images only where there will be some.
    if (deforming && under_fit_cap(R_, tris)) *deforming = true;
    if (tris.size() < 2 * kRegionTriangles) {
      const uint32_t seed = tris[0];
      std::shared_ptr<const DeformedImages> images;
      if (deformed) images = fit_deformation(tris, {&tris, 1}, {&fit->transform, 1});
      add(std::move(tris), seed, fit->transform, std::move(images));
      continue;
    }
    match::IcpOptions local = icp;
    local.point_weight = 0.1;
    std::vector<Region> regions = split_regions(R_, tris, kRegionTriangles);
    std::vector<std::vector<uint32_t>> parts;
    for (Region& r : regions) parts.push_back(std::move(r.triangles));
    const std::vector<match::RigidTransform> motions =
        agreeing_region_motions(R_, normals_, *t_icp_, parts, fit->transform, local);
    const std::shared_ptr<const DeformedImages> images =
        deformed ? fit_deformation(tris, parts, motions) : nullptr;
    for (size_t r = 0; r < parts.size(); ++r)
      add(std::move(parts[r]), regions[r].seed, motions[r], images);
  }
  return out;
}

void Planner::use_patches(std::vector<PatchInfo> patches) {
  patches_ = std::move(patches);
  placements_.assign(R_.vertex_count(), Placement());
}

void Planner::reset_plan() {
  plan_ = PredictedFrame();
  layout_ = ReuseLayout();
  in_b_.clear();
  seam_ = Seam();
  a_finder_.reset();
  a_triangles_.clear();
  a_origin_.clear();
  split_targets_.clear();
  split_parent_.clear();
  seam_failure_.clear();
}

// Component reuse first (rigid images, then, where they leave a remainder and a component
// deforms, its non-rigid fit); where that leaves a remainder, the matcher's patches too, and the
// smallest payload wins.
StatusOr<std::optional<PredictedFrame>> Planner::run() {
  MC_RETURN_IF_ERROR(prepare());
  std::optional<PredictedFrame> best;
  size_t best_bytes = SIZE_MAX;
  PredictorStats best_stats = stats_;
  auto consider = [&](std::optional<PredictedFrame> candidate, const char* source) -> Status {
    stats_.source = source;
    if (!candidate) return Status();
    MC_ASSIGN_OR_RETURN(auto bytes, serialize_predicted_frame(*candidate, ref_.mesh));
    if (bytes.size() < best_bytes) {
      best_bytes = bytes.size();
      best = std::move(candidate);
      best_stats = stats_;
      // A later candidate whose remainder alone is as large cannot win: its plan gives up
      // there (spec/MATCHING.md "Giving up early").
      if (useful_below_ == 0 || best_bytes < useful_below_) useful_below_ = best_bytes;
    }
    return Status();
  };
  const PredictorStats fresh = stats_;
  std::string component_failure;
  if (options_.component_reuse) {
    // Rigid images first; where a component deforms and they leave a remainder, the
    // components' non-rigid fit too (spec/MATCHING.md "Non-rigid images").
    bool deforming = false;
    for (const bool deformed : {false, true}) {
      if (deformed && !(deforming && options_.deformed_reuse)) break;
      stats_ = fresh;
      reset_plan();
      const auto start = std::chrono::steady_clock::now();
      use_patches(component_patches(deformed, deformed ? nullptr : &deforming));
      stats_.match_seconds = seconds_since(start);
      stats_.matched_patches = uint32_t(patches_.size());
      MC_ASSIGN_OR_RETURN(auto candidate, plan());
      const bool complete = candidate && candidate->remainder.empty();
      component_failure = stats_.failure;
      MC_RETURN_IF_ERROR(
          consider(std::move(candidate), deformed ? "deformed components" : "components"));
      if (complete) {
        stats_ = best_stats;
        return best;
      }
    }
    if (!options_.matcher_reuse) {
      if (!best) best_stats = stats_;
      stats_ = best_stats;
      return best;
    }
  }
  const PredictorStats after_components = stats_;
  stats_ = fresh;
  reset_plan();
  auto start = std::chrono::steady_clock::now();
  MC_ASSIGN_OR_RETURN(match_, match::match_meshes(R_, T_, options_.match));
  stats_.match_seconds = seconds_since(start);
  stats_.matched_patches = uint32_t(match_.patches.size());
  std::vector<PatchInfo> matched;
  for (const match::MatchedPatch& p : match_.patches) matched.push_back(make_patch_info(p));
  use_patches(std::move(matched));
  MC_ASSIGN_OR_RETURN(auto candidate, plan());
  MC_RETURN_IF_ERROR(consider(std::move(candidate), "matcher"));
  if (!best) {
    // Neither planned: report the matcher's failure (the components' when only they ran).
    best_stats = stats_;
    if (best_stats.failure.empty()) best_stats.failure = after_components.failure;
  }
  stats_ = best_stats;
  stats_.component_failure = component_failure;
  return best;
}

// The tight fit keeps reuse the rounds would otherwise drop, and once in a while that reuse
// leaves a seam that cannot be closed where the loose fit's plan closes it (tvmc-collision
// frame 21 from a keyframe of frame 20): a frame that the tight fit could not plan is planned
// once more with the loose fit everywhere.
StatusOr<std::optional<PredictedFrame>> Planner::plan() {
  const PredictorStats before = stats_;
  MC_ASSIGN_OR_RETURN(auto tight, plan_with(true));
  if (tight || !tightened_ || stats_.failure == kNotSmaller) return tight;
  return plan_again(before, [this] { return plan_with(false); });
}

StatusOr<std::optional<PredictedFrame>> Planner::plan_again(
    const PredictorStats& before,
    const std::function<StatusOr<std::optional<PredictedFrame>>()>& again) {
  const double first_seconds = stats_.plan_seconds;
  const uint32_t first_rounds = stats_.rounds;
  stats_ = before;
  reset_plan();
  MC_ASSIGN_OR_RETURN(auto second, again());
  stats_.plan_seconds += first_seconds;
  stats_.rounds += first_rounds;
  return second;
}

StatusOr<std::optional<PredictedFrame>> Planner::plan_with(bool tight_fit) {
  tight_fit_ = tight_fit;
  tightened_ = false;
  const PredictorStats before = stats_;
  MC_ASSIGN_OR_RETURN(auto gentle, plan_once(false));
  if (gentle || stats_.failure == kNotSmaller ||
      !(lowest_over_bound_ <= kBroadRetryFactor * options_.max_error))
    return gentle;
  return plan_again(before, [this] { return plan_once(true); });
}

StatusOr<std::optional<PredictedFrame>> Planner::plan_once(bool broad) {
  const auto start = std::chrono::steady_clock::now();
  lowest_over_bound_ = std::numeric_limits<double>::infinity();
  far_drops_.clear();
  if (patches_.empty()) {
    stats_.failure = "no patch to reuse";
    return std::optional<PredictedFrame>();
  }
  initial_labels();
  for (uint32_t l : plan_.labels) stats_.matched_triangles += l != 0;
  tight_.assign(R_.vertex_count(), 0);
  int tightenings = 0;
  int fold_fixes = 0;
  int split_passes = 0, island_passes = 0;
  split_targets_.clear();
  // A seam that cannot be closed loses the reuse around the trouble and the frame is planned
  // again; the first max_seam_repairs times that spends no round. Out of both, the reuse goes
  // by whole components.
  int repairs = 0;
  auto repair_seam = [&](std::span<const uint32_t> around, int& round) {
    const bool costs_no_round = repairs < options_.max_seam_repairs;
    drop_around(around, !costs_no_round && round + 1 >= options_.max_rounds);
    if (costs_no_round) ++repairs, --round;
  };
  for (int round = 0; round < options_.max_rounds; ++round) {
    stats_.rounds = uint32_t(round + 1 + repairs);
    for (int iter = 0; iter < 16; ++iter) {
      const bool topo = clean_reuse();
      bool moved = false;
      MC_RETURN_IF_ERROR(place_vertices(&moved));
      if (!topo && !moved) break;
    }
    if (layout_.vertices.empty()) break;
    MC_RETURN_IF_ERROR(fit_offsets(options_.fit_iterations));
    MC_ASSIGN_OR_RETURN(DecodedFrame reused, decode_reuse());
    MC_RETURN_IF_ERROR(cover(reused));
    for (int k = 0; k < 8 && clean_remainder(); ++k) {
    }
    const SeamInput seam_in = seam_input(reused);
    if (!zip_seam(seam_in, seam_)) {
      seam_failure_ = seam_.failure;
      if (seam_.trouble.empty()) break;
      // Islands of the remainder inside the reuse that the seam cannot reach are split
      // instead, where they are near it (no round spent; spec/MATCHING.md "Splits inside the
      // reuse").
      if (island_passes < kSplitPasses && add_split_targets(island_targets_)) {
        ++island_passes;
        --round;
        continue;
      }
      repair_seam(seam_.trouble, round);
      continue;
    }
    if (std::vector<uint32_t> conflicts = seam_conflicts(seam_in, seam_); !conflicts.empty()) {
      seam_failure_ = "the seam would leave irregular edges";
      repair_seam(conflicts, round);
      continue;
    }
    if (std::vector<uint32_t> under = reused_under_folds(reused.mesh); !under.empty()) {
      if (fold_fixes < options_.max_fold_fixes) {
        for (uint32_t f : under) plan_.labels[f] = 0;
        stats_.dropped_folds += uint32_t(under.size());
        ++fold_fixes;
        --round;
        continue;
      }
      // Out of fixes, the folds left are a seam that cannot be closed: the reuse around them
      // goes as around any other.
      std::vector<uint32_t> around;
      for (uint32_t f : under)
        for (uint32_t v : R_.triangles[f]) around.push_back(layout_.slot[v]);
      seam_failure_ = "the seam would fold";
      repair_seam(around, round);
      continue;
    }
    MC_RETURN_IF_ERROR(encode_remainder(reused));
    // The promise of --max-error, checked on what the decoder will output.
    MC_ASSIGN_OR_RETURN(auto bytes, serialize_predicted_frame(plan_, ref_.mesh));
    // Rounds only give reuse up, so the remainder grows with them: once it alone is as large
    // as the keyframe, a later round rarely makes a payload the encoder would use (not never:
    // a better fit may cover more; spec/MATCHING.md "Giving up early").
    if (useful_below_ > 0 && plan_.remainder.size() + plan_.strip.size() >= useful_below_) {
      stats_.failure = kNotSmaller;
      stats_.plan_seconds = seconds_since(start);
      return std::optional<PredictedFrame>();
    }
    MC_ASSIGN_OR_RETURN(
        DecodedFrame decoded,
        decode_predicted_frame(bytes, ref_, settings_.quantization_bits, uint64_t(1) << 28));
    // Seams must not add cracks or fold-overs: the decoded frame may have no more irregular
    // edges than the new frame has. Otherwise drop the reuse around them and plan again.
    const std::vector<uint32_t> irregular = irregular_edge_vertices(decoded.mesh.triangles);
    const std::vector<uint32_t> pinched = pinched_vertices(decoded.mesh.triangles);
    if (irregular.size() > t_irregular_edge_vertices_ || pinched.size() > t_pinched_count_) {
      std::vector<uint32_t> near;
      const uint32_t reused_n = region_vertex_count();
      std::vector<uint32_t> trouble = irregular;
      trouble.insert(trouble.end(), pinched.begin(), pinched.end());
      for (uint32_t v : trouble) {
        if (v < reused_n) {
          near.push_back(v);
          continue;
        }
        add_near(to_eigen(decoded.mesh.positions[v]), near);
      }
      seam_failure_ = "the seam left irregular edges";
      repair_seam(near, round);
      continue;
    }
    // Area-weighted samples rarely land on the small triangles of a seam, nor on the one spot
    // of a large fill triangle that bulges off the surface: every triangle's centroid, corners
    // and edge midpoints are checked too, both ways, and the seam and remainder triangles of
    // the decoded frame on a grid of kSeamGrid intervals per side.
    const Surface D = match::surface_from_arrays(decoded.mesh.positions, decoded.mesh.triangles);
    MC_ASSIGN_OR_RETURN(match::ClosestPointFinder d_finder, match::ClosestPointFinder::build(D));
    const int threads = thread_count(options_.match.threads);
    const std::vector<match::AreaSample> d_samples =
        samples_by_triangle(D, kCheckSamples, kCheckSeed + 1);
    const double largest = std::max(
        {largest_grid_distance(D, *t_finder_, a_triangles_.size(), threads, refine_above()),
         largest_grid_distance(T_, d_finder, T_.triangle_count(), threads, refine_above()),
         largest_sample_distance(t_samples_, d_finder, threads),
         largest_sample_distance(d_samples, *t_finder_, threads)});
    stats_.hausdorff_rel = largest / diag_;
    if (stats_.hausdorff_rel > kSampledMargin * options_.max_error) {
      lowest_over_bound_ = std::min(lowest_over_bound_, stats_.hausdorff_rel);
      // Drop the reuse where the two surfaces are far apart (the remainder takes it) and plan
      // again; the last round gives up.
      if (round + 1 < options_.max_rounds) {
        MC_ASSIGN_OR_RETURN(FarPlaces far, far_places(decoded, far_fraction(round, broad)));
        // First the fit there tightens and its residuals go back to rounding (no round spent,
        // once per place).
        if (tightenings < kMaxTightenings && tighten_around(far.reused)) {
          ++tightenings;
          tightened_ = true;
          --round;
          continue;
        }
        // Then the places inside the reuse are split (no round spent where nothing is
        // dropped), and the reuse around the others dropped.
        if (split_passes < kSplitPasses && add_split_targets(far.splits)) {
          ++split_passes;
          seam_failure_ = kOverBound;
          if (far.unsplit.empty()) {
            --round;
            continue;
          }
          drop_far(far.unsplit);
          continue;
        }
        if (!far.reused.empty()) {
          seam_failure_ = kOverBound;
          drop_far(far.reused);
          continue;
        }
      }
      stats_.failure = kOverBound;
      stats_.plan_seconds = seconds_since(start);
      return std::optional<PredictedFrame>();
    }
    stats_.reused_triangles = 0;
    for (uint32_t l : plan_.labels) stats_.reused_triangles += l != 0;
    stats_.plan_seconds = seconds_since(start);
    return std::optional<PredictedFrame>(std::move(plan_));
  }
  stats_.plan_seconds = seconds_since(start);
  stats_.failure = layout_.vertices.empty() ? "nothing reusable within the error bound"
                                            : "the seam could not be closed: " + seam_failure_;
  return std::optional<PredictedFrame>();
}

}  // namespace

Status set_patch_sources(std::string_view name, PredictorOptions& options) {
  if (name != "auto" && name != "components" && name != "matcher")
    return invalid_argument("--patches must be auto, components or matcher");
  options.component_reuse = name != "matcher";
  options.matcher_reuse = name != "components";
  options.same_connectivity = name == "auto";
  return Status::ok_status();
}

StatusOr<std::optional<PredictedFrame>> MatcherPredictor::predict(const DecodedFrame& reference,
                                                                  const Mesh& frame,
                                                                  const KeyframeSettings& settings,
                                                                  uint64_t useful_below,
                                                                  const Mesh* reference_input) {
  stats_ = PredictorStats();
  if (reference.mesh.empty() || frame.empty()) {
    stats_.failure = "empty frame";
    return std::optional<PredictedFrame>();
  }
  // CGAL and the standard library report some failures (precondition violations on
  // degenerate input, allocation) by exceptions; they stop at this boundary.
  try {
    if (options_.same_connectivity && reference_input) {
      const auto start = std::chrono::steady_clock::now();
      MC_ASSIGN_OR_RETURN(std::optional<PredictedFrame> same,
                          predict_same_connectivity(reference, *reference_input, frame, settings,
                                                    options_.max_error));
      stats_.plan_seconds = seconds_since(start);
      if (same) {
        MC_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes,
                            serialize_predicted_frame(*same, reference.mesh));
        if (useful_below == 0 || bytes.size() < useful_below) {
          stats_.source = "same connectivity";
          stats_.matched_patches = 1;
          stats_.reused_triangles = uint32_t(reference.mesh.triangle_count());
          return same;
        }
      }
    }
    Planner planner(reference, frame, settings, options_, useful_below, stats_);
    return planner.run();
  } catch (const std::exception& e) {
    return internal_error(std::string("predictor: ") + e.what());
  }
}

std::string MatcherPredictor::settings_json() const {
  nlohmann::json j;
  j["max_error"] = options_.max_error;
  j["seeding"] = options_.match.seeding == match::Seeding::kIdentity ? "identity" : "descriptors";
  j["max_error_rel_match"] = options_.match.max_error_rel;
  j["patches"] = !options_.matcher_reuse    ? "components"
                 : options_.component_reuse ? "auto"
                                            : "matcher";
  return j.dump();
}

}  // namespace mc
