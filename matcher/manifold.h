// Manifold checks: the thesis's §2.2 "manifold criteria" broken into countable, local defects,
// and the three patch criteria of §4.1 (no edge in more than two triangles; every triangle
// shares an edge; the triangles around a vertex are connectable through that fan). Defects are
// counted, never fatal: §2.2 asks for the criteria to hold only locally, so callers decide
// what to skip. One pass over the half-edges, grouped by their lower vertex with a counting
// sort: linear in the triangle count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "matcher/surface.h"

namespace mc::match {

struct ManifoldReport {
  uint64_t nonmanifold_edges = 0;     // edge in more than two triangles (§4.1 criterion 1)
  uint64_t isolated_triangles = 0;    // triangle sharing no edge with another (criterion 2)
  uint64_t nonmanifold_vertices = 0;  // triangles around a vertex not connectable through its
                                      // fan (criterion 3)
  uint64_t inconsistent_edges = 0;    // two triangles traverse their shared edge in the same
                                      // direction (not orientable as given, §2.2)
  uint64_t boundary_edges = 0;        // edge with one triangle (open boundary)
  uint64_t skipped_triangles = 0;     // repeated or out-of-range index: not examined
  uint32_t boundary_loops = 0;        // connected sets of boundary edges
  uint32_t components = 0;            // vertex-connected sets of triangles
  uint64_t vertices = 0;              // vertices used by an examined triangle
  uint64_t edges = 0;
  uint64_t triangles = 0;             // examined triangles
  int64_t euler_characteristic = 0;   // V - E + F over used vertices

  // No nonmanifold edge or vertex and no inconsistent edge.
  bool is_manifold() const {
    return nonmanifold_edges == 0 && nonmanifold_vertices == 0 && inconsistent_edges == 0;
  }
  bool is_closed_manifold() const { return is_manifold() && boundary_edges == 0; }
  // A topological disk, what parametrization (§4.2) needs: manifold, one component, one
  // boundary loop, Euler characteristic 1.
  bool is_disk() const {
    return is_manifold() && components == 1 && boundary_loops == 1 && euler_characteristic == 1;
  }
  // Genus of a manifold report with one component: (2 - chi - loops) / 2.
  int64_t genus() const {
    return (2 - euler_characteristic - int64_t(boundary_loops)) / 2;
  }
};

// Checks the whole triangle list as one mesh. Triangles with an index >= vertex_count or a
// repeated index are counted in skipped_triangles and otherwise ignored.
ManifoldReport check_manifold(std::span<const Tri> triangles, size_t vertex_count);

// One report per label: triangle t belongs to triangle_label[t] < label_count (a label past
// label_count skips the triangle). An edge or vertex is counted in the label of its first
// triangle, so labels should be unions of connected components (as preprocess() makes them).
// `components` of each report counts the vertex-connected sets inside that label.
std::vector<ManifoldReport> check_manifold_per_label(std::span<const Tri> triangles,
                                                     size_t vertex_count,
                                                     std::span<const uint32_t> triangle_label,
                                                     uint32_t label_count);

// Per-triangle and per-vertex defect flags, for callers that trim rather than count
// (patch extraction, §4.1).
struct ManifoldFlags {
  std::vector<uint8_t> triangle_on_nonmanifold_edge;  // per triangle
  std::vector<uint8_t> triangle_isolated;             // per triangle
  std::vector<uint8_t> vertex_nonmanifold;            // per vertex: fan not connectable
  std::vector<uint8_t> vertex_on_boundary;            // per vertex: on an edge with one triangle
};
ManifoldFlags manifold_flags(std::span<const Tri> triangles, size_t vertex_count);

}  // namespace mc::match
