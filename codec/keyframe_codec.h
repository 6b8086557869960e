// Keyframes: a frame coded on its own as a Draco mesh (Google Draco 1.5, edgebreaker
// connectivity + quantized, predicted positions). The keyframe payload of a .mcs stream is
// exactly the Draco bitstream, so `mcdec --format glb --draco` can copy it into a glTF
// KHR_draco_mesh_compression primitive without re-encoding (spec/FORMAT.md, "Keyframe
// payload").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"

namespace mc {

struct KeyframeSettings {
  int quantization_bits = 11;  // --qp: position quantization, 1..30 (Draco's range)
  int compression_level = 7;   // --cl: 0 (fastest) .. 10 (smallest); Draco speed = 10 - cl
};

Status validate(const KeyframeSettings& settings);

// Encodes `mesh` with Draco as `draco_encoder -qp <qp> -cl <cl>` does for the same mesh. An
// empty mesh (no triangles) encodes to an empty payload.
StatusOr<std::vector<uint8_t>> encode_keyframe(const Mesh& mesh, const KeyframeSettings& settings);

// Decodes a keyframe payload. Untrusted input: fails with kCorruptStream for anything Draco
// rejects, for a point cloud, or for faces indexing past the vertices, and with
// kLimitExceeded when the decoded mesh has more than `max_elements` vertices or triangles.
StatusOr<Mesh> decode_keyframe(std::span<const uint8_t> payload,
                               uint64_t max_elements = uint64_t(1) << 28);

// A Draco mesh with one unsigned integer per vertex besides its position (a GENERIC
// attribute, coded losslessly): the remainder of a predicted frame and its weld values
// (codec/predicted_frame.h). `values` has one entry per vertex.
StatusOr<std::vector<uint8_t>> encode_labelled_mesh(const Mesh& mesh,
                                                    std::span<const uint32_t> values,
                                                    const KeyframeSettings& settings);
struct LabelledMesh {
  Mesh mesh;
  std::vector<uint32_t> values;  // one per decoded vertex
};
// As decode_keyframe(); also fails when the payload has no one-component GENERIC attribute.
StatusOr<LabelledMesh> decode_labelled_mesh(std::span<const uint8_t> payload,
                                            uint64_t max_elements = uint64_t(1) << 28);

}  // namespace mc
