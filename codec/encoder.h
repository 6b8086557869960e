// Encoder: frames in, a .mcs stream out, in bounded memory (a frame, its reference and the
// reference's input frame at a time).
//
// A group of frames starts with a keyframe (a Draco mesh, codec/keyframe_codec.h); with a
// FramePredictor, later frames of the group may be predicted frames (format 1.2: range-coded
// residuals, codec/predicted_frame.h) that reuse patches of the decoder's reconstruction of
// the frame before. The loop is closed: the encoder decodes every payload it writes with the
// decoder's own functions, and that reconstruction is the next frame's reference, so errors
// do not drift. A predicted frame is written only when it is smaller than `predicted_limit`
// times the frame's keyframe; otherwise, after `gop` frames, or when the predictor finds
// nothing to reuse, a keyframe.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "base/status.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh.h"
#include "codec/predicted_frame.h"
#include "format/container.h"

namespace mc {

// Plans predicted frames; codec/frame_predictor.h implements it with the matcher (which the
// decoder does not need, so this library does not link it).
class FramePredictor {
 public:
  virtual ~FramePredictor() = default;
  // A predicted frame coding `frame` from `reference` (the decoder's reconstruction of the
  // frame before), or nullopt when nothing can be reused. `useful_below`: a payload of that
  // many bytes or more will not be used (the frame's keyframe is that size), so a predictor
  // may give up once it knows its plan cannot be smaller; 0 for no limit. `reference_input`:
  // the input frame `reference` was coded from, when known (null otherwise).
  virtual StatusOr<std::optional<PredictedFrame>> predict(const DecodedFrame& reference,
                                                          const Mesh& frame,
                                                          const KeyframeSettings& settings,
                                                          uint64_t useful_below,
                                                          const Mesh* reference_input) = 0;
  // The settings to record in the stream header (compact JSON object members, may be "").
  virtual std::string settings_json() const { return ""; }
};

struct EncoderOptions {
  KeyframeSettings keyframe;  // --qp, --cl
  bool intra = false;         // --intra: every frame a keyframe
  uint32_t gop = 30;          // --gop: longest keyframe interval (frames per group)
  // --predicted-limit: a predicted frame is written only when its payload is smaller than
  // this fraction of the frame's own keyframe, in (0, 1]. Below 1 because a predicted frame
  // has a larger error than its keyframe and its successors inherit the reference: at equal
  // error a barely smaller predicted frame is a loss (spec/MATCHING.md "Keyframe margin").
  double predicted_limit = 0.6;
  FramePredictor* predictor = nullptr;  // none (or intra): keyframes only; must outlive it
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
  // Predicted frames: how much of the decoded frame comes from reused patches.
  uint32_t patches = 0;                // patches reused
  uint32_t reused_triangles = 0;       // decoded triangles that are moved reference triangles
  double reused_area_fraction = 0.0;   // their share of the decoded frame's area
  uint64_t remainder_bytes = 0;        // the Draco remainder inside the payload
  uint64_t strip_bytes = 0;            // the coded strip inside the payload (format 1.5)
  uint32_t weld_radius = 0;            // its welds: 0 by attribute (or no remainder), else by
                                       // position within this many step/256 (format 1.3)
  uint32_t weld_exceptions = 0;        // ... and the points where that rule is overridden
  uint64_t predicted_bytes = 0;        // payload of the predicted candidate (0: none made)
  std::string keyframe_reason;         // why a keyframe ("first", "gop", "intra",
                                       // "no reuse", "smaller", "empty", or
                                       // "predictor error: ...")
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
  const Mesh& last_decoded() const { return last_.mesh; }
  const DecodedFrame& last_decoded_state() const { return last_; }

 private:
  struct Candidate;  // one coded form of a frame
  Status write(const Mesh& frame, Candidate& chosen, uint64_t draco_bytes, FrameStats* stats);
  // The payload size from which a predicted frame is not written (predicted_limit x keyframe).
  uint64_t useful_below(const std::vector<uint8_t>& keyframe) const {
    return uint64_t(std::ceil(options_.predicted_limit * double(keyframe.size())));
  }

  Encoder(fmt::ByteSink* sink, std::unique_ptr<fmt::ContainerWriter> writer,
          EncoderOptions options)
      : sink_(sink), writer_(std::move(writer)), options_(std::move(options)) {}

  fmt::ByteSink* sink_;

  std::unique_ptr<fmt::ContainerWriter> writer_;
  EncoderOptions options_;
  uint32_t frame_count_ = 0;
  Box3f bbox_;
  DecodedFrame last_;
  Mesh last_input_;  // the input frame last_ was coded from (for FramePredictor::predict)
  uint32_t since_keyframe_ = 0;  // frames since the last keyframe
  bool finished_ = false;
};

// The per-stream settings JSON the encoder stores in the sequence header.
std::string encoder_settings_json(const EncoderOptions& options);
// "meshcache <version>"
std::string encoder_name();

}  // namespace mc
