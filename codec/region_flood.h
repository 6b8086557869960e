// Labels by a flood from seeds (format 1.7, spec/FORMAT.md "Flood labels"): which patch reuses
// each reused triangle of the reference, given only which triangles are reused and one seed
// triangle per connected piece of a patch.
//
// Where one rigid motion does not fit a component, the encoder reuses it as regions of about
// 300 triangles, each with its own motion (spec/MATCHING.md "Regions that agree at their
// borders"). Coded triangle by triangle (codec/label_coder.h) the labels pay for every
// triangle along a region's border: on blobs48's predicted frames 16.7 of the labels' 21.4 KB,
// where the mask of reused triangles alone costs 4.6 KB. The regions are arbitrary cuts of the
// surface, so the decoder can cut them itself: here each seed's label spreads breadth first
// over the reused triangles from corner to corner, every triangle taking the label that
// reaches it first. The encoder cuts its regions the same way (from farthest-point seeds) and
// relabels its plan by the flood after every drop, so the flood gives back its labels exactly.
// A seed costs about 3 bytes.
//
// The flood reads each reused triangle's corners once: 0.19-0.28 ms for the 8.7k reused
// triangles of a blobs48 frame, 0.11-0.17 ms for tvmc-collision's 5.8-6.0k, on the reference
// machine (spreading across shared edges instead, checking each triangle at a corner for the
// edge's other end, took about 0.5 ms a blobs48 frame; cutting the regions from the reference
// alone, with farthest-point seeds and a geodesic Voronoi split in the decoder, 1.2-1.7 ms:
// spec/MATCHING.md "Regions the decoder cuts", "Regions by a flood the decoder repeats"). With
// the mask's decoding that is about twice what the neighbour coding costs, so the encoder takes
// the flood only where it saves as much as that coding must (codec/predicted_frame.cpp,
// kTrianglesPerSavedLabelByte).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

struct RegionSeed {
  uint32_t triangle = 0;  // a reused triangle of the reference
  uint32_t label = 0;     // its patch label, 1..P
  bool operator==(const RegionSeed&) const = default;
};

// The flood: labels[f] for every triangle f with reused[f] != 0 that a seed reaches through
// corners of reused triangles, 0 elsewhere (`reused` may be labels themselves). The queue starts
// with the seeds in the order given; a triangle taken from it spreads its label at each of its
// corners t[0], t[1], t[2] in turn that no earlier triangle has spread at: every reused triangle
// with that corner not yet labelled takes the label (in ascending order) and joins the queue. A
// seed on a triangle already labelled (by an earlier seed of the same triangle) is skipped, and so
// is a seed of label 0 or on a triangle that is not reused or past the end. Corners are vertex
// indices below `vertices` (a corner at or past it spreads nothing). `*unreached` (optional) counts
// the reused triangles left at 0.
std::vector<uint32_t> flood_labels(std::span<const Triangle> triangles, size_t vertices,
                                   std::span<const uint32_t> reused,
                                   std::span<const RegionSeed> seeds, size_t* unreached = nullptr);

// The Labels field of format 1.7 (spec/FORMAT.md "Flood labels"): the seed count, per seed (in
// ascending triangle order) the gap to the previous seed's triangle (the triangle itself for
// the first, else minus one) and ZigZag(label - (previous label + 1)), the previous label 0 at
// first; then which triangles are reused, as labels of one patch (codec/label_coder.h).
// Nothing when the seeds do not ascend or the flood from them does not give back `labels`.
std::optional<std::vector<uint8_t>> encode_flood_labels(std::span<const Triangle> triangles,
                                                        size_t vertices,
                                                        std::span<const uint32_t> labels,
                                                        std::span<const RegionSeed> seeds);

// The labels of such a field, one per triangle, each at most `patches`, and its seeds.
// kCorruptStream when the field is not one: a seed count above the triangles or half the
// field, seeds past the triangles or on one not reused, a seed label outside 1..patches, a
// mask that does not use the bytes exactly, or a reused triangle that no seed reaches.
StatusOr<std::vector<uint32_t>> decode_flood_labels(std::span<const uint8_t> bytes,
                                                    std::span<const Triangle> triangles,
                                                    size_t vertices, uint32_t patches,
                                                    std::vector<RegionSeed>& seeds);

}  // namespace mc
