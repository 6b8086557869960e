// See fit_hits.h.
#include "codec/fit_hits.h"

#include <limits>
#include <optional>
#include <utility>

#include "base/parallel.h"

namespace mc {

using match::Surface;
using match::Vec3;

FitHits::FitHits(size_t reference_vertices, size_t reference_triangles, std::vector<Vec3> t_points)
    : t_points_(std::move(t_points)),
      vertex_at_(reference_vertices, Vec3::Constant(std::numeric_limits<double>::quiet_NaN())),
      vertex_hit_(reference_vertices),
      centroid_hit_(reference_triangles),
      a_triangle_(reference_triangles, kNone) {}

bool FitHits::update(const Surface& a, std::span<const uint32_t> vertex_ref,
                     std::span<const uint32_t> triangle_ref,
                     const match::ClosestPointFinder& t_finder, int threads) {
  // Built anew: refitting the last one's boxes is faster but searches the triangles in
  // another order, which picks another of two equally near triangles and so another plan
  // (tvmc-collision frame 26, 1,762 -> 1,755 bytes).
  const auto a_finder = match::ClosestPointFinder::build(a);
  if (!a_finder.ok()) return false;
  const size_t n = a.vertex_count(), nt = a.triangle_count();
  std::vector<uint8_t> vertex_moved(n), triangle_changed(nt);
  for (size_t i = 0; i < n; ++i) vertex_moved[i] = !(vertex_at_[vertex_ref[i]] == a.positions[i]);
  Surface changed;  // the triangles moved or newly reused
  changed.positions = a.positions;
  std::vector<uint32_t> changed_index;  // changed's triangle -> a's
  for (uint32_t j = 0; j < nt; ++j) {
    const match::Tri& t = a.triangles[j];
    // a_triangle_ is still the last update's: kNone for a triangle it did not reuse.
    triangle_changed[j] = a_triangle_[triangle_ref[j]] == kNone || vertex_moved[t[0]] ||
                          vertex_moved[t[1]] || vertex_moved[t[2]];
    if (!triangle_changed[j]) continue;
    changed.triangles.push_back(t);
    changed_index.push_back(j);
  }
  for (uint32_t f : reused_list_) a_triangle_[f] = kNone;
  reused_list_.assign(triangle_ref.begin(), triangle_ref.end());
  for (uint32_t j = 0; j < nt; ++j) a_triangle_[triangle_ref[j]] = j;
  auto changed_finder = match::ClosestPointFinder::build(changed);  // fails: no area changed
  t_hits_a_.resize(t_points_.size());
  if (t_hit_.empty()) t_hit_.assign(t_points_.size(), Hit{kNone});
  parallel_ranges(t_points_.size(), threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      Hit& hit = t_hits_a_[k];
      const uint32_t was = t_hit_[k].triangle;
      const uint32_t j = was == kNone ? kNone : a_triangle_[was];
      if (j == kNone || triangle_changed[j]) {
        hit = a_finder->closest(t_points_[k]);
      } else {
        hit = t_hit_[k];
        hit.triangle = j;
        if (!changed_finder.ok()) continue;
        if (auto nearer = changed_finder->closest_within(t_points_[k], hit.distance)) {
          hit = *nearer;
          hit.triangle = changed_index[nearer->triangle];
        }
      }
    }
  });
  for (size_t k = 0; k < t_points_.size(); ++k) {
    t_hit_[k] = t_hits_a_[k];
    t_hit_[k].triangle = triangle_ref[t_hits_a_[k].triangle];
  }
  parallel_ranges(n + nt, threads, [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      if (k < n && vertex_moved[k]) {
        vertex_hit_[vertex_ref[k]] = t_finder.closest(a.positions[k]);
      } else if (k >= n && triangle_changed[k - n]) {
        const match::Tri& t = a.triangles[k - n];
        const Vec3 c = (a.positions[t[0]] + a.positions[t[1]] + a.positions[t[2]]) / 3.0;
        centroid_hit_[triangle_ref[k - n]] = t_finder.closest(c);
      }
    }
  });
  a_hits_.resize(n + nt);
  for (size_t i = 0; i < n; ++i) {
    a_hits_[i] = vertex_hit_[vertex_ref[i]];
    vertex_at_[vertex_ref[i]] = a.positions[i];
  }
  for (uint32_t j = 0; j < nt; ++j) a_hits_[n + j] = centroid_hit_[triangle_ref[j]];
  return true;
}

}  // namespace mc
