// Decoder: a .mcs stream in, frames out. Treats every stream as untrusted: the container
// checks structure, CRCs and limits (format/container.h); the decoder checks that every
// decoded frame matches the counts its index entry promises. Keyframes are Draco meshes;
// predicted frames (format 1.1; range-coded residuals since 1.2, remainders welded by position
// since 1.3) are rebuilt from the frame before them (codec/predicted_frame.h). Random access
// decodes from the nearest keyframe at or before the requested frame; the last decoded frame is
// kept, so sequential access decodes each frame once. Builds without CGAL.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "base/status.h"
#include "codec/mesh.h"
#include "codec/predicted_frame.h"
#include "format/container.h"

namespace mc {

struct DecoderOptions {
  fmt::Limits limits;
};

class Decoder {
 public:
  static StatusOr<Decoder> open(std::unique_ptr<fmt::ByteSource> source,
                                const DecoderOptions& options = {});
  // Opens a file without reading it whole.
  static StatusOr<Decoder> open_file(const std::string& path, const DecoderOptions& options = {});

  const fmt::SequenceHeader& header() const { return reader_->header(); }
  const std::vector<fmt::FrameInfo>& frames() const { return reader_->frames(); }
  const std::optional<std::string>& metadata() const { return reader_->metadata(); }
  uint32_t frame_count() const { return uint32_t(reader_->frames().size()); }
  // The stream's format minor version (1.minor), which predicted payloads are parsed by.
  uint16_t format_minor() const { return reader_->format_minor(); }

  // Decodes frame `index` (any order; sequential access is cheapest).
  StatusOr<Mesh> decode_frame(uint32_t index);
  // The same, with persistent vertex ids and each vertex's source in frame index - 1.
  StatusOr<DecodedFrame> decode_frame_state(uint32_t index);
  // The frame's payload as stored (a keyframe's payload is its Draco bitstream).
  StatusOr<std::vector<uint8_t>> frame_payload(uint32_t index) {
    return reader_->read_frame(index);
  }

 private:
  Decoder(std::unique_ptr<fmt::ContainerReader> reader, DecoderOptions options)
      : reader_(std::move(reader)), options_(options) {}

  StatusOr<DecodedFrame> decode_one(uint32_t index, const DecodedFrame* reference);
  Status advance_to(uint32_t index);  // leaves frame `index` in cached_

  std::unique_ptr<fmt::ContainerReader> reader_;
  DecoderOptions options_;
  std::optional<uint32_t> cached_index_;  // the frame in cached_
  DecodedFrame cached_;
};

}  // namespace mc
