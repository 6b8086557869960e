// The seam of a predicted frame (codec/frame_predictor.h, step 4; spec/MATCHING.md "Reuse in
// the codec", "Seam"): how the remainder (the new frame's triangles that no reused patch
// covers) is joined to the reused region without a crack.
//
// Snap and fill. Every remainder vertex on the seam moves onto its nearest reused boundary
// vertex (and is welded to it); what lies between the reused boundary and the snapped
// remainder edges is a set of polygons whose corners are all reused vertices, traced as cycles
// of directed edges with the gap on their left and closed by ear clipping: the fill rule of
// codec/seam_fill.h, which a format 1.4 decoder applies itself. That handles any
// number of loops on either side (a remainder loop running along several reused components,
// reused holes with no remainder inside) without pairing loops. Nearest-vertex snapping alone
// is not one-to-one along the boundaries: a remainder loop can step forward along the reused
// loop where it should step back, and lay a remainder triangle over a reused one. So along
// each remainder loop the targets are kept monotone (such a step collapses the remainder edge
// instead), and the reused region is kept free of chords (codec/frame_predictor.cpp,
// drop_chords). A remainder edge snapped across a bulge of the reused boundary would leave a
// gap polygon lying over reused triangles, filled facing the other way (a fold): its
// triangle becomes a fan over the bulge where that fan faces the new frame's way, and the
// planner drops the reuse under any fold that is left (spec/MATCHING.md "Folds"). Whatever is
// left is found before any coding: seam_conflicts() lists the
// reused vertices at edges of the planned frame that are not met once each way and at
// vertices with more than one fan; the planner drops the reuse there and plans again.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "codec/mesh.h"
#include "matcher/surface.h"

namespace mc {

// A seam corner that is a reused vertex: kReusedBit | its canonical index (ascending reference
// vertex order, codec/predicted_frame.h); other corners are new-frame vertex indices.
inline constexpr uint32_t kReusedBit = 0x80000000u;

struct SeamInput {
  const Mesh& reused;                  // the reused region as decoded (canonical indices)
  const match::Surface& frame;         // the new frame
  const match::Adjacency& frame_vertex_triangles;
  std::span<const uint8_t> in_remainder;  // per new-frame triangle: not covered
  const std::unordered_set<uint64_t>& frame_directed_edges;  // (a << 32) | b
  const std::unordered_set<uint32_t>& frame_pinched;  // new-frame vertices with several fans
  // The corners of the reused triangle closest to a point.
  std::function<Triangle(const match::Vec3&)> nearest_reused;
};

struct Seam {
  std::vector<match::Tri> remainder;  // remainder triangles after snapping
  std::vector<match::Tri> fill;       // the gap polygons' triangles (reused corners only)
  std::string failure;                // why zip_seam() failed
  std::vector<uint32_t> trouble;      // reused vertices (canonical) to drop the reuse around
};

// Snaps and fills. False (with `failure` and, where the reuse should shrink, `trouble`) when
// a remainder vertex is too far from every reused boundary vertex, a boundary is not simple,
// or a gap polygon cannot be traced or cut.
bool zip_seam(const SeamInput& in, Seam& seam);

// Reused vertices (canonical) at the edges of the planned frame (reused triangles, snapped
// remainder, fill) that are not met once in each direction, and at its vertices with more
// than one fan (new-frame vertices: the corners of the reused triangle nearest to them),
// except what the new frame itself has. Empty when the seam is closed and manifold.
std::vector<uint32_t> seam_conflicts(const SeamInput& in, const Seam& seam);

// Directed boundary edges of a triangle subset, as next[a] = b with the subset on the left;
// false (and `*pinched` = a) when a vertex a has two outgoing boundary edges. `interior_only`:
// skip edges that have no opposite triangle in the whole surface either (its own boundary).
bool boundary_next(const std::vector<match::Tri>& triangles, std::span<const uint8_t> in_set,
                   bool interior_only, std::unordered_map<uint32_t, uint32_t>& next,
                   uint32_t* pinched = nullptr);

// Vertices on edges that are not used exactly once in each direction (open, nonmanifold or
// inconsistently oriented edges).
std::vector<uint32_t> irregular_edge_vertices(const std::vector<Triangle>& triangles);

// Vertices whose triangles form more than one fan (a pinch: two sheets touching at a point),
// ascending; a boundary vertex with one open fan is not one.
// Where a directed edge is used twice, irregular_edge_vertices() tells.
std::vector<uint32_t> pinched_vertices(const std::vector<Triangle>& triangles);

}  // namespace mc
