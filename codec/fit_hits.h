// The closest points the predictor's fit of the reused vertices makes its rows from
// (codec/frame_predictor.cpp, Planner::fit_offsets; spec/MATCHING.md "The fit's closest points
// kept from one search to the next"): of the new frame's points on the reused surface as the fit
// moves it, and of the reused surface's vertices and centroids on the new frame.
//
// They are kept from one search to the next (the fit's steps and the planner's rounds, which
// change the reused surface a little each time), with each vertex's position and which
// reference triangles were reused: a vertex or centroid that did not move keeps its hit; a
// new-frame point whose closest triangle did not change can only come nearer to a changed one
// (moved or newly reused), so it is searched among those within its old distance, which a point
// away from them leaves after a few box tests; only the others are searched again. The
// distances are those of searching all; where two triangles are at exactly one distance the
// kept one stays, where a full search takes the first its walk meets.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "matcher/closest_point.h"
#include "matcher/surface.h"

namespace mc {

class FitHits {
 public:
  using Hit = match::ClosestPointFinder::Hit;

  // For a reference of the given size; t_points: the new frame's points (fixed).
  FitHits(size_t reference_vertices, size_t reference_triangles, std::vector<match::Vec3> t_points);

  std::span<const match::Vec3> t_points() const { return t_points_; }

  // The reused surface `a` now: its vertex i is reference vertex vertex_ref[i], its triangle j
  // reference triangle triangle_ref[j] (all below the sizes given to the constructor, each
  // reference triangle once). `t_finder`: the new frame's. False, and nothing searched, where
  // `a` has no triangle of positive area.
  bool update(const match::Surface& a, std::span<const uint32_t> vertex_ref,
              std::span<const uint32_t> triangle_ref, const match::ClosestPointFinder& t_finder,
              int threads);

  // After update(): per new-frame point its hit on `a` (triangle: an index in `a`).
  std::span<const Hit> t_hits() const { return t_hits_a_; }
  // After update(): per vertex of `a`, then per triangle of `a` (its centroid), the hit on the
  // new frame.
  std::span<const Hit> a_hits() const { return a_hits_; }

 private:
  static constexpr uint32_t kNone = UINT32_MAX;
  std::vector<match::Vec3> t_points_;
  std::vector<Hit> t_hit_;              // triangle: a reference triangle (kNone: none yet)
  std::vector<match::Vec3> vertex_at_;  // per reference vertex: where its hit was searched from
  std::vector<Hit> vertex_hit_;
  std::vector<Hit> centroid_hit_;  // per reference triangle
  // Reference triangle -> its index in the last update's surface (kNone: not reused there),
  // and the triangles that update reused.
  std::vector<uint32_t> a_triangle_, reused_list_;
  std::vector<Hit> t_hits_a_, a_hits_;
};

}  // namespace mc
