// Preprocessing of one frame for the matcher: thesis ch. 2 (§2.1 closed triangle meshes,
// §2.2 manifold criteria checked locally, §2.3 cleaning of small components).
//
// Input is triangles (the mesh readers triangulate). Steps: drop triangles that use a NaN/Inf
// position; weld exactly-duplicate vertices (bitwise equal after -0 -> +0); drop degenerate
// triangles (a repeated index, or exactly zero area by an exact collinearity predicate) and
// duplicate triangles (same vertex set in any order or orientation; the first is kept); split
// vertex-connected components; optionally drop components under N vertices (cleaning); check
// the manifold criteria per component and count the defects. Defects never abort the run.
// What the matcher skips is still coded by the codec: cleaning serves the matcher only.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "matcher/manifold.h"
#include "matcher/surface.h"

namespace mc::match {

struct PreprocessOptions {
  uint32_t min_component_vertices = 0;  // cleaning (§2.3): 0 keeps every component
};

inline constexpr uint32_t kNoVertex = UINT32_MAX;

struct PreprocessResult {
  Surface surface;                           // welded; only referenced vertices, in order of
                                             // first reference by a kept triangle
  std::vector<uint32_t> triangle_component;  // component id per triangle of `surface`
  std::vector<uint32_t> source_triangle;     // index of each kept triangle in the input
  std::vector<uint32_t> vertex_map;          // input vertex -> surface vertex, or kNoVertex
  std::vector<ManifoldReport> components;    // per connected component, ids in order of the
                                             // component's first triangle
  uint64_t welded_vertices = 0;              // input vertices merged into an equal earlier one
  uint64_t nonfinite_triangles = 0;          // used a NaN or infinite position
  uint64_t degenerate_triangles = 0, duplicate_triangles = 0;
  uint64_t removed_components = 0, removed_triangles = 0;  // by cleaning
};

// Fails only on malformed arrays (an index past the position array, more than 2^32 - 2
// vertices); every geometric defect is counted and handled.
StatusOr<PreprocessResult> preprocess(std::span<const std::array<float, 3>> positions,
                                      std::span<const Tri> triangles,
                                      const PreprocessOptions& options = {});

}  // namespace mc::match
