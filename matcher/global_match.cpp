// Global bijective matching of two meshes: thesis ch. 5 (Algorithm 4; §5.1 and Algorithm 5
// through matcher/patch_sync), with the improvements of ch. 7 noted where they are used. See
// global_match.h for the steps and spec/MATCHING.md ("Global matching") for the choices.
#include "matcher/global_match.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <ctime>
#include <exception>
#include <numeric>
#include <thread>
#include <unordered_map>

#include "matcher/patch_sync.h"
#include "matcher/point_kd_tree.h"

namespace mc::match {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int32_t kNone = -1;
constexpr int kMaxPasses = 1000;  // expansion passes per stage (each adds patches or stops)

Status check_surface(const Surface& s, const char* name) {
  if (s.triangle_count() == 0) return invalid_argument(std::string("match_meshes: ") + name + " has no triangles");
  for (const Vec3& p : s.positions)
    if (!p.allFinite()) return invalid_argument(std::string("match_meshes: ") + name + " has a non-finite position");
  for (const Tri& t : s.triangles)
    for (uint32_t v : t)
      if (v >= s.vertex_count())
        return invalid_argument(std::string("match_meshes: ") + name + " has a vertex index out of range");
  return Status::ok_status();
}

Status check_options(const MatchOptions& o) {
  if (!(o.max_error_rel > 0.0)) return invalid_argument("match_meshes: max_error_rel must be > 0");
  if (o.threads < 0 || o.threads > 256) return invalid_argument("match_meshes: threads must be in [0, 256]");
  if (o.patch_area_fractions.empty() || o.patch_area_fractions.size() > 16)
    return invalid_argument("match_meshes: patch_area_fractions needs 1 to 16 stages");
  for (double f : o.patch_area_fractions)
    if (!(f > 0.0 && f <= 1.0)) return invalid_argument("match_meshes: patch area fractions must be in (0, 1]");
  if (!(o.min_patch_triangles >= 3.0) || !(o.max_patch_triangles >= o.min_patch_triangles) ||
      o.max_patch_triangles > 1e6)
    return invalid_argument("match_meshes: need 3 <= min_patch_triangles <= max_patch_triangles <= 1e6");
  if (!(o.seed_spacing > 0.0 && o.seed_spacing < 100.0))
    return invalid_argument("match_meshes: seed_spacing must be in (0, 100)");
  if (o.max_rounds < 1 || o.max_rounds > 1000) return invalid_argument("match_meshes: max_rounds must be in [1, 1000]");
  if (o.idle_passes < 1 || o.idle_passes > 1000) return invalid_argument("match_meshes: idle_passes must be in [1, 1000]");
  if (o.grow_steps < 0 || o.grow_steps > 8 || !(o.grow_factor > 1.0 && o.grow_factor <= 16.0))
    return invalid_argument("match_meshes: grow_steps must be in [0, 8], grow_factor in (1, 16]");
  if (!(o.failed_spacing >= 0.0 && o.failed_spacing <= 100.0))
    return invalid_argument("match_meshes: failed_spacing must be in [0, 100]");
  if (!(o.radius_factor >= 0.0) || !(o.neighbour_weight >= 0.0))
    return invalid_argument("match_meshes: radius_factor and neighbour_weight must be >= 0");
  return Status::ok_status();
}

double joint_diagonal(const Surface& a, const Surface& b) {
  Vec3 lo = Vec3::Constant(HUGE_VAL), hi = -lo;
  for (const Surface* s : {&a, &b})
    for (const Vec3& p : s->positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

Vec3 centroid(const Surface& s, uint32_t t) {
  return (s.corner(t, 0) + s.corner(t, 1) + s.corner(t, 2)) / 3.0;
}

// Closest point on the target among the triangles not excluded, searched around the nearest
// target vertices (as ICP and patch_pair do; the exclusion filter is why this is not theirs).
class TargetLocator {
 public:
  explicit TargetLocator(const Surface& s)
      : s_(s), cloud_{&s.positions}, tree_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(10)),
        vt_(vertex_triangles(s)) {
    tree_.buildIndex();
  }
  std::optional<SurfacePoint> nearest(const Vec3& p, std::span<const uint8_t> excluded) const {
    constexpr size_t kK = 12;
    uint32_t idx[kK];
    double d2[kK];
    const size_t n = tree_.knnSearch(p.data(), kK, idx, d2);
    std::optional<SurfacePoint> best;
    double best_d = HUGE_VAL;
    for (size_t i = 0; i < n; ++i)
      for (uint32_t t : vt_.of(idx[i])) {
        if (!excluded.empty() && excluded[t]) continue;
        const TriangleProjection w = project_on_triangle(p, s_.corner(t, 0), s_.corner(t, 1), s_.corner(t, 2));
        const SurfacePoint sp{t, w.u, w.v};
        const double d = (s_.point(sp) - p).squaredNorm();
        if (d < best_d || (d == best_d && best && t < best->triangle)) best_d = d, best = sp;
      }
    return best;
  }

 private:
  const Surface& s_;
  PointCloud cloud_;
  PointKdTree tree_;
  Adjacency vt_;
};

// Poisson-disk acceptance of points offered in a fixed order (hash grid of cell = spacing).
class DiskSampler {
 public:
  explicit DiskSampler(double spacing) : r_(spacing) {}
  bool try_add(const Vec3& p) {
    if (near(p)) return false;
    add(p);
    return true;
  }
  void add(const Vec3& p) { grid_[key(cell(p))].push_back(p); }
  // Whether a point closer than the spacing was added.
  bool near(const Vec3& p) const {
    const Eigen::Vector3i c = cell(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == grid_.end()) continue;
          for (const Vec3& q : it->second)
            if ((q - p).squaredNorm() < r_ * r_) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i cell(const Vec3& p) const {
    return {int(std::floor(p.x() / r_)), int(std::floor(p.y() / r_)), int(std::floor(p.z() / r_))};
  }
  static uint64_t key(const Eigen::Vector3i& c) {
    return (uint64_t(uint32_t(c.x()) & 0x1fffff) << 42) | (uint64_t(uint32_t(c.y()) & 0x1fffff) << 21) |
           uint64_t(uint32_t(c.z()) & 0x1fffff);
  }
  double r_;
  std::unordered_map<uint64_t, std::vector<Vec3>> grid_;
};

struct Candidate {
  SurfacePoint source, target;
  std::optional<RigidTransform> initial;  // nullopt: ICP from the seed frames
  double area = 0.0;
};

struct Evaluated {
  Status status;
  std::optional<PatchPair> pair;  // set when valid, synchronized and under the threshold
  double error_rel = 0.0;
  bool valid = false, over_threshold = false, sync_failed = false;
  std::string reason;  // why match_patch_pair found the pair invalid
  PairTimings timings;
  double sync_ms = 0.0;
};

double thread_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// An accepted patch's bookkeeping beyond MatchedPatch.
struct Accepted {
  std::unordered_map<uint32_t, uint32_t> target_local;  // parent target triangle -> local
};

class GlobalMatcher {
 public:
  GlobalMatcher(const Surface& source, const Surface& target, const MatchOptions& options)
      : src_(source), tgt_(target), o_(options), sctx_(make_patch_context(source)),
        tctx_(make_patch_context(target)), locator_(target),
        src_excluded_(source.triangle_count(), 0), tgt_excluded_(target.triangle_count(), 0),
        src_owner_(source.triangle_count(), kNone), tgt_ring_(target.triangle_count()),
        has_image_(source.vertex_count(), 0), image_(source.vertex_count()) {
    threads_ = o_.threads > 0 ? o_.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    r_.source_area = source.area();
    r_.target_area = target.area();
    r_.diagonal = joint_diagonal(source, target);
    mean_triangle_area_ = r_.source_area / double(source.triangle_count());
  }

  StatusOr<MatchResult> run() {
    if (!(r_.diagonal > 0.0) || !(r_.source_area > 0.0) || !(r_.target_area > 0.0))
      return invalid_argument("match_meshes: a mesh has zero area or extent");
    MC_ASSIGN_OR_RETURN(std::vector<Candidate> initial, initial_candidates());
    MC_RETURN_IF_ERROR(run_rounds(std::move(initial), true));
    // Line 11: expansion from the matched domain's border, at the initial size first, then at
    // each smaller one, pass after pass while a pass adds patches.
    for (size_t stage = 0; stage < o_.patch_area_fractions.size(); ++stage) {
      const double area = stage_area(stage);
      std::vector<uint8_t> tried(src_.triangle_count(), 0);
      // Seeds whose pair failed at this size block the frontier near them (within
      // failed_spacing stage radii): a region that failed once rarely passes on the next try.
      DiskSampler failed(std::max(1e-300, o_.failed_spacing * std::sqrt(area / kPi)));
      for (int pass = 0, idle = 0; pass < kMaxPasses && idle < o_.idle_passes; ++pass) {
        std::vector<Candidate> c = expansion_candidates(area, tried, o_.failed_spacing > 0 ? &failed : nullptr);
        if (c.empty()) break;
        const size_t before = r_.patches.size();
        std::vector<Vec3> failures;
        MC_RETURN_IF_ERROR(run_rounds(std::move(c), false, &failures));
        for (const Vec3& p : failures) failed.add(p);
        idle = r_.patches.size() == before ? idle + 1 : 0;
      }
    }
    finish();
    return std::move(r_);
  }

 private:
  // Stage 0's area clamped to the triangle bounds; later stages keep the fractions' ratios
  // to stage 0 (so the sizes still decrease when the clamp is active), floored at the minimum.
  double stage_area(size_t stage) const {
    const std::vector<double>& f = o_.patch_area_fractions;
    const double lo = o_.min_patch_triangles * mean_triangle_area_;
    const double a0 = std::clamp(f[0] * r_.source_area, lo, o_.max_patch_triangles * mean_triangle_area_);
    return std::max(lo, a0 * f[stage] / f[0]);
  }

  // Algorithm 4 line 7: seed pairs.
  StatusOr<std::vector<Candidate>> initial_candidates() {
    const double area = stage_area(0);
    std::vector<Candidate> out;
    if (o_.seeding == Seeding::kDescriptors) {
      SeedOptions so = o_.seeds;
      so.threads = std::max(1, std::min(threads_, 2));
      MC_ASSIGN_OR_RETURN(SeedResult seeds, find_seeds(src_, tgt_, so));
      for (const SeedPair& s : seeds.seeds) out.push_back({s.source.point, s.target.point, std::nullopt, area});
      return out;
    }
    // kIdentity: Poisson-disk spread over triangle centroids in index order.
    DiskSampler disk(o_.seed_spacing * std::sqrt(area / kPi));
    for (uint32_t t = 0; t < src_.triangle_count(); ++t) {
      const Vec3 c = centroid(src_, t);
      if (!disk.try_add(c)) continue;
      const std::optional<SurfacePoint> q = locator_.nearest(c, {});
      if (q) out.push_back({SurfacePoint{t, 1.0 / 3, 1.0 / 3}, *q, RigidTransform{}, area});
    }
    return out;
  }

  // Algorithm 4 line 11: seeds on unmatched source triangles touching the matched domain,
  // each with the transform of the patch it touches.
  std::vector<Candidate> expansion_candidates(double area, std::vector<uint8_t>& tried,
                                              const DiskSampler* failed) {
    std::vector<int32_t> vertex_owner(src_.vertex_count(), kNone);
    for (uint32_t t = 0; t < src_.triangle_count(); ++t)
      if (src_owner_[size_t(t)] != kNone)
        for (uint32_t v : src_.triangles[t])
          if (vertex_owner[v] == kNone || src_owner_[t] < vertex_owner[v]) vertex_owner[v] = src_owner_[t];
    DiskSampler disk(o_.seed_spacing * std::sqrt(area / kPi));
    std::vector<Candidate> out;
    for (uint32_t t = 0; t < src_.triangle_count(); ++t) {
      if (src_excluded_[t] || tried[t]) continue;
      int32_t owner = kNone;
      for (uint32_t v : src_.triangles[t])
        if (vertex_owner[v] != kNone && (owner == kNone || vertex_owner[v] < owner)) owner = vertex_owner[v];
      if (owner == kNone) continue;
      const Vec3 c = centroid(src_, t);
      if (failed && failed->near(c)) continue;
      if (!disk.try_add(c)) continue;
      tried[t] = 1;
      const MatchedPatch& q = r_.patches[size_t(owner)];
      const RigidTransform x{q.rotation, q.translation};
      const std::optional<SurfacePoint> p = locator_.nearest(x.apply(c), tgt_excluded_);
      if (p) out.push_back({SurfacePoint{t, 1.0 / 3, 1.0 / 3}, *p, x, area});
    }
    return out;
  }

  // Lines 8-10 for one batch: match all candidates, accept greedily, re-match the deferred.
  // `failures` (may be null) receives the source seed points of candidates without a pair.
  Status run_rounds(std::vector<Candidate> candidates, bool retry_deferred,
                    std::vector<Vec3>* failures = nullptr) {
    for (int round = 0; round < o_.max_rounds && !candidates.empty(); ++round) {
      std::vector<Evaluated> ev(candidates.size());
      evaluate_all(candidates, ev);
      for (const Evaluated& e : ev) MC_RETURN_IF_ERROR(e.status);
      if (failures)
        for (size_t i = 0; i < ev.size(); ++i)
          if (!ev[i].pair) failures->push_back(src_.point(candidates[i].source));
      std::vector<size_t> order;
      for (size_t i = 0; i < ev.size(); ++i)
        if (ev[i].pair) order.push_back(i);
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return ev[a].error_rel < ev[b].error_rel; });
      std::vector<uint8_t> src_touched(src_.vertex_count(), 0), tgt_touched(tgt_.triangle_count(), 0);
      std::vector<Candidate> deferred;
      for (size_t i : order) {
        PatchPair& pair = *ev[i].pair;
        const std::vector<uint32_t> used = used_target_triangles(pair);
        bool conflict = false;
        for (uint32_t v : pair.source.vertex_ids) conflict = conflict || src_touched[v];
        for (uint32_t t : used) conflict = conflict || tgt_touched[t];
        if (conflict) {
          deferred.push_back(candidates[i]);
          continue;
        }
        if (overlaps_accepted(pair)) {
          ++r_.overlapping;
          continue;
        }
        for (uint32_t v : pair.source.vertex_ids) src_touched[v] = 1;
        for (uint32_t t : used) tgt_touched[t] = 1;
        accept(std::move(pair), used, ev[i].error_rel);
      }
      if (!retry_deferred) break;
      candidates = std::move(deferred);
    }
    return Status::ok_status();
  }

  void evaluate_all(const std::vector<Candidate>& c, std::vector<Evaluated>& ev) {
    std::atomic<size_t> next{0};
    auto work = [&] {
      for (size_t i = next++; i < c.size(); i = next++) evaluate(c[i], ev[i]);
    };
    const int n = std::min<int>(threads_, int(c.size()));
    std::vector<std::thread> pool;
    for (int k = 1; k < n; ++k) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
    for (const Evaluated& e : ev) {
      ++r_.candidates;
      r_.valid_candidates += e.valid;
      r_.over_threshold += e.over_threshold;
      r_.sync_failed += e.sync_failed;
      PairTimings& t = r_.pair_timings;
      t.extract += e.timings.extract, t.icp += e.timings.icp, t.parametrize += e.timings.parametrize;
      t.align += e.timings.align, t.validate += e.timings.validate, t.error += e.timings.error;
      t.map += e.timings.map;
      r_.sync_ms += e.sync_ms;
      if (!e.reason.empty()) {
        ++r_.invalid_reasons[e.reason];
      }
    }
  }

  // One candidate against the state at the start of the round (read only: thread safe).
  // Ch. 7 "dynamic patch size": a pair that is accepted at its stage's size is matched again
  // from the same seeds at grow_factor times the area, up to grow_steps times, while it stays
  // valid and under the threshold; the largest such pair is the candidate.
  void evaluate(const Candidate& c, Evaluated& e) const {
    attempt(c, c.area, e);
    double area = c.area;
    for (int step = 0; step < o_.grow_steps && e.pair; ++step) {
      area *= o_.grow_factor;
      Evaluated bigger;
      attempt(c, area, bigger);
      PairTimings& t = e.timings;
      t.extract += bigger.timings.extract, t.icp += bigger.timings.icp;
      t.parametrize += bigger.timings.parametrize, t.align += bigger.timings.align;
      t.validate += bigger.timings.validate, t.error += bigger.timings.error, t.map += bigger.timings.map;
      e.sync_ms += bigger.sync_ms;
      if (!bigger.status.ok()) return void(e.status = bigger.status);
      if (!bigger.pair) break;
      e.pair = std::move(bigger.pair);
      e.error_rel = bigger.error_rel;
    }
  }

  void attempt(const Candidate& c, double area, Evaluated& e) const {
    try {
      PairOptions po = o_.pair;
      po.patch.area = area;
      // A geodesic radius bound as well: next to matched regions a patch grown by area alone
      // creeps along their border, farther than its target (grown from one seed) reaches.
      po.patch.radius = o_.radius_factor * std::sqrt(area / kPi);
      po.icp_initial = c.initial;
      // Ch. 7 "ICP modification": pull the source vertices already matched nearby (within
      // 1.25 patch radii of the seed) towards their images, so that the new patch's motion
      // agrees with its neighbours' and synchronization (§5.1) moves its boundary little.
      IcpConstraint constraint;
      if (o_.neighbour_weight > 0.0) {
        const Vec3 seed = src_.point(c.source);
        const double reach = 1.25 * std::sqrt(area / kPi);
        for (uint32_t v : imaged_vertices_)
          if ((src_.positions[v] - seed).squaredNorm() < reach * reach) {
            constraint.source_points.push_back(src_.positions[v]);
            constraint.target_points.push_back(tgt_.point(image_[v]));
          }
        constraint.weight = o_.neighbour_weight;
        if (!constraint.source_points.empty()) po.icp_constraint = &constraint;
      }
      po.trim_target = false;  // trimmed here after synchronization: the used triangles
      po.build_map = false;  // synchronize_pair builds the final map
      auto pair = match_patch_pair(src_, sctx_, c.source, tgt_, tctx_, c.target, po, src_excluded_,
                                   tgt_excluded_);
      if (!pair.ok()) return void(e.status = pair.status());
      e.timings = pair->timings;
      if (!pair->valid) return void(e.reason = pair->reason);
      e.valid = true;
      const double t0 = thread_ms();
      auto sync = synchronize_pair(*pair, {has_image_, image_}, po);
      e.sync_ms = thread_ms() - t0;
      if (!sync.ok()) return void(e.status = sync.status());
      if (!sync->valid) {
        e.sync_failed = true;
        e.reason = pair->reason;
        return;
      }
      e.error_rel = pair->error.e_tot_normalized / (r_.diagonal * r_.diagonal);
      if (!(e.error_rel < o_.max_error_rel)) return void(e.over_threshold = true);
      e.pair.emplace(std::move(pair).value());
    } catch (const std::exception& ex) {
      e.status = internal_error(std::string("match_meshes: ") + ex.what());
    }
  }

  static std::vector<uint32_t> used_target_triangles(const PatchPair& pair) {
    std::vector<uint32_t> used;
    for (size_t t = 0; t < pair.target.triangle_ids.size(); ++t)
      if (t < pair.error.target_used.size() && pair.error.target_used[t]) used.push_back(pair.target.triangle_ids[t]);
    return used;
  }

  // Images of different patches must not overlap: the images of the new source patch's
  // boundary triangle centroids (strictly inside its image) and of its boundary vertices not
  // shared with accepted patches (not on their image boundaries) must not fall in an accepted
  // patch's image. Accepted images can only be met on their open border triangles.
  bool overlaps_accepted(const PatchPair& pair) {
    std::vector<uint8_t> on_boundary(pair.source.mesh.vertex_count(), 0);
    for (uint32_t v : pair.source_param.boundary) on_boundary[v] = 1;
    auto claimed = [&](const SurfacePoint& local_source) {
      const std::optional<SurfacePoint> q = pair.map->to_target(local_source);
      if (!q) return false;
      const uint32_t parent = pair.target.triangle_ids[q->triangle];
      for (uint32_t owner : tgt_ring_[parent]) {
        const Accepted& a = accepted_[owner];
        const auto it = a.target_local.find(parent);
        if (it != a.target_local.end() && r_.patches[owner].pair.map->to_source({it->second, q->u, q->v}))
          return true;
      }
      return false;
    };
    for (uint32_t t = 0; t < pair.source.mesh.triangle_count(); ++t) {
      const Tri& tri = pair.source.mesh.triangles[t];
      if (!on_boundary[tri[0]] && !on_boundary[tri[1]] && !on_boundary[tri[2]]) continue;
      if (claimed({t, 1.0 / 3, 1.0 / 3})) return true;
      for (int k = 0; k < 3; ++k) {
        const uint32_t v = tri[size_t(k)];
        if (!on_boundary[v] || has_image_[pair.source.vertex_ids[v]]) continue;
        if (claimed({t, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0})) return true;
      }
    }
    return false;
  }

  void accept(PatchPair&& pair, const std::vector<uint32_t>& used, double error_rel) {
    const uint32_t id = uint32_t(r_.patches.size());
    // Record the boundary images first (synchronized vertices keep theirs).
    const std::vector<std::optional<SurfacePoint>> images = boundary_images(pair);
    for (size_t k = 0; k < images.size(); ++k) {
      const uint32_t v = pair.source.vertex_ids[pair.source_param.boundary[k]];
      if (images[k] && !has_image_[v]) has_image_[v] = 1, image_[v] = *images[k], imaged_vertices_.push_back(v);
    }
    for (uint32_t t : pair.source.triangle_ids) src_excluded_[t] = 1, src_owner_[t] = int32_t(id);
    exclude_target_interior(pair, id);
    Accepted a;
    for (uint32_t t = 0; t < pair.target.triangle_ids.size(); ++t) a.target_local[pair.target.triangle_ids[t]] = t;
    accepted_.push_back(std::move(a));
    MatchedPatch m;
    m.source_triangles = pair.source.triangle_ids;
    m.target_triangles = used;
    m.rotation = pair.icp.transform.rotation;
    m.translation = pair.icp.transform.translation;
    m.source_area = pair.error.area_source;
    m.target_area = pair.error.area_target;
    m.error = pair.error.e_tot_normalized;
    m.error_rel = error_rel;
    m.pair = std::move(pair);
    r_.patches.push_back(std::move(m));
  }

  // The used target triangles two vertex rings deep from the image's outside stay open to
  // later patches (so patches can connect, §5.1); the rest of the image is excluded.
  void exclude_target_interior(const PatchPair& pair, uint32_t id) {
    const Surface& m = pair.target.mesh;
    std::vector<uint8_t> outer(m.vertex_count(), 0);
    for (uint32_t v : pair.target_param.boundary) outer[v] = 1;
    for (uint32_t t = 0; t < m.triangle_count(); ++t)
      if (!pair.error.target_used[t])
        for (uint32_t v : m.triangles[t]) outer[v] = 1;
    // One ring of used triangles around the outside; the final test below adds the second.
    std::vector<uint8_t> next = outer;
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      const Tri& tri = m.triangles[t];
      if (pair.error.target_used[t] && (outer[tri[0]] || outer[tri[1]] || outer[tri[2]]))
        for (uint32_t v : tri) next[v] = 1;
    }
    outer = std::move(next);
    for (uint32_t t = 0; t < m.triangle_count(); ++t) {
      if (!pair.error.target_used[t]) continue;
      const Tri& tri = m.triangles[t];
      const uint32_t parent = pair.target.triangle_ids[t];
      if (outer[tri[0]] || outer[tri[1]] || outer[tri[2]]) tgt_ring_[parent].push_back(id);
      else tgt_excluded_[parent] = 1;
    }
  }

  void finish() {
    double src = 0, tgt = 0, e = 0, a = 0;
    for (const MatchedPatch& p : r_.patches) {
      src += p.source_area;
      tgt += p.target_area;
      e += p.pair.error.e_tot;
      a += p.pair.error.area_source + p.pair.error.area_target;
    }
    r_.source_area_fraction = src / r_.source_area;
    r_.target_area_fraction = tgt / r_.target_area;
    r_.error_per_area = a > 0 ? e / a : 0.0;
    r_.error_per_area_rel = r_.error_per_area / (r_.diagonal * r_.diagonal);
  }

  const Surface& src_;
  const Surface& tgt_;
  const MatchOptions& o_;
  PatchContext sctx_, tctx_;
  TargetLocator locator_;
  int threads_ = 1;
  double mean_triangle_area_ = 0.0;
  std::vector<uint8_t> src_excluded_, tgt_excluded_;
  std::vector<int32_t> src_owner_;
  std::vector<std::vector<uint32_t>> tgt_ring_;  // accepted patches whose open image border uses it
  std::vector<uint8_t> has_image_;
  std::vector<SurfacePoint> image_;
  std::vector<uint32_t> imaged_vertices_;  // vertices with has_image_, in recording order
  std::vector<Accepted> accepted_;
  MatchResult r_;
};

}  // namespace

StatusOr<MatchResult> match_meshes(const Surface& source, const Surface& target,
                                   const MatchOptions& options) {
  MC_RETURN_IF_ERROR(check_surface(source, "source"));
  MC_RETURN_IF_ERROR(check_surface(target, "target"));
  MC_RETURN_IF_ERROR(check_options(options));
  try {
    GlobalMatcher m(source, target, options);
    return m.run();
  } catch (const std::exception& e) {
    return internal_error(std::string("match_meshes: ") + e.what());
  }
}

}  // namespace mc::match
