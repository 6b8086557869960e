// Predicted frames for a frame whose connectivity is the previous input frame's (a deforming
// character, a cloth or a skinned cache: the same triangles over the same vertices, moved).
// The encoder knows the correspondence exactly there, so no patch matching is needed: every
// reference triangle is reused by one patch (the best rigid motion of the whole frame) and
// every vertex carries a vector residual to its own new position. There is no remainder and
// no seam, and the decoded frame keeps the reference's connectivity and vertex ids
// (spec/MATCHING.md "Same connectivity").
//
// The reference is the decoder's reconstruction of the previous frame, whose vertices Draco
// (or an earlier predicted frame) may have reordered: each is mapped to the previous input
// vertex nearest to it, and the map is used only when it is a bijection that carries every
// reference triangle, with its orientation, onto an input triangle.
#pragma once

#include <optional>

#include "base/status.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh.h"
#include "codec/predicted_frame.h"

namespace mc {

// The predicted frame coding `frame` from `reference` (the decoded `previous_input`), or
// nullopt when `frame` and `previous_input` do not have the same triangles, when the
// reference's vertices do not map one to one onto `previous_input`'s, or when the decoded
// frame would be more than `max_error` x the frame's bounding-box diagonal from `frame`
// (vertex-wise, which bounds the Hausdorff distance since the triangles correspond).
StatusOr<std::optional<PredictedFrame>> predict_same_connectivity(const DecodedFrame& reference,
                                                                  const Mesh& previous_input,
                                                                  const Mesh& frame,
                                                                  const KeyframeSettings& settings,
                                                                  double max_error);

}  // namespace mc
