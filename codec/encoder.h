// Encoder: frames in, a .mcs stream out, in bounded memory (one frame at a time).
//
// Format v1.0 streams consist of keyframes only: every frame is a Draco mesh
// (codec/keyframe_codec.h) in a keyframe chunk of the container (format/container.h). The
// encoder decodes what it writes (the closed loop that predicted frames will need), so the
// frame index records the decoded vertex and triangle counts a decoder must reproduce.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "base/status.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh.h"
#include "format/container.h"

namespace mc {

struct EncoderOptions {
  KeyframeSettings keyframe;  // --qp, --cl
  bool intra = false;         // --intra: every frame a keyframe (the only kind in v1.0)
  uint32_t frame_rate_num = 0, frame_rate_den = 1;  // 0 = unknown
  std::string metadata_json;  // optional UTF-8 JSON stored in the metadata chunk
};

// What the encoder did with one frame.
struct FrameStats {
  uint32_t index = 0;
  fmt::FrameType type = fmt::FrameType::kKeyframe;
  uint32_t vertices = 0, triangles = 0;                  // of the input frame
  uint32_t decoded_vertices = 0, decoded_triangles = 0;  // of the decoded frame
  uint64_t bytes = 0;        // bytes this frame adds to the stream (chunk + index entry)
  uint64_t draco_bytes = 0;  // per-frame Draco at the same qp/cl (the reference size)
  double encode_seconds = 0, decode_seconds = 0;
};

class Encoder {
 public:
  // `sink` must outlive the encoder. Writes the file and sequence headers.
  static StatusOr<Encoder> create(fmt::ByteSink* sink, const EncoderOptions& options);

  // Codes one frame. A frame with no triangles is a valid (empty) keyframe.
  Status add_frame(const Mesh& frame, FrameStats* stats = nullptr);
  // Writes metadata, the frame index and the footer; patches the header's frame count and
  // bounding box. The stream is complete only after finish() returns ok.
  Status finish();

  uint32_t frame_count() const { return frame_count_; }
  // The decoder's reconstruction of the last frame added.
  const Mesh& last_decoded() const { return last_decoded_; }

 private:
  Encoder(fmt::ByteSink* sink, std::unique_ptr<fmt::ContainerWriter> writer,
          EncoderOptions options)
      : sink_(sink), writer_(std::move(writer)), options_(std::move(options)) {}

  fmt::ByteSink* sink_;

  std::unique_ptr<fmt::ContainerWriter> writer_;
  EncoderOptions options_;
  uint32_t frame_count_ = 0;
  Box3f bbox_;
  Mesh last_decoded_;
  bool finished_ = false;
};

// The per-stream settings JSON the encoder stores in the sequence header.
std::string encoder_settings_json(const EncoderOptions& options);
// "meshcache <version>"
std::string encoder_name();

}  // namespace mc
