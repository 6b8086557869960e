// ContainerWriter: writes a .mcs 1.x stream front to back (spec/FORMAT.md). The file header
// is written at begin() as 1.0, and the sequence header with placeholder frame count and
// bounding box; finish() rewrites both in place with their CRCs: the minor version becomes the
// newest one a frame needs (1 for a predicted frame, or what add_frame() was told the payload
// needs), so a keyframe-only stream stays 1.0 byte for byte.
// Neither can change size because the patched fields are fixed-width.
#include <algorithm>
#include <cmath>

#include "format/bytes.h"
#include "format/container.h"
#include "format/container_shared.h"
#include "format/crc32c.h"

namespace mc::fmt {
namespace {

using namespace layout;

std::vector<uint8_t> encode_chunk(uint8_t type, std::span<const uint8_t> body) {
  ByteWriter w;
  w.put_u8(type);
  w.put_varint(body.size());
  w.put_bytes(body);
  w.put_u32(crc32c(w.bytes().data(), w.size()));
  return w.take();
}

std::vector<uint8_t> encode_file_header(uint16_t minor) {
  ByteWriter w;
  w.put_bytes(kFileMagic);
  w.put_u16(kFormatMajor);
  w.put_u16(minor);
  w.put_u32(0);  // flags: all reserved
  w.put_u32(crc32c(w.bytes().data(), w.size()));
  return w.take();
}

std::vector<uint8_t> encode_footer(uint64_t index_offset) {
  ByteWriter w;
  w.put_u64(index_offset);
  w.put_bytes(kFooterMagic);
  w.put_u32(crc32c(w.bytes().data(), w.size()));
  return w.take();
}

std::vector<uint8_t> encode_sequence_header(const SequenceHeader& h) {
  ByteWriter w;
  w.put_u32(h.frame_count);
  w.put_u32(h.frame_rate_num);
  w.put_u32(h.frame_rate_den);
  for (float v : h.bbox_min) w.put_f32(v);
  for (float v : h.bbox_max) w.put_f32(v);
  w.put_u8(h.quantization_bits);
  w.put_u8(h.compression_level);
  w.put_u32(h.gop);
  w.put_varint(h.encoder.size());
  w.put_bytes(h.encoder);
  w.put_varint(h.settings.size());
  w.put_bytes(h.settings);
  return encode_chunk(kChunkSequenceHeader, w.bytes());
}

// Frame index body; `first_offset` is where the first frame chunk may start.
std::vector<uint8_t> encode_index(const std::vector<FrameInfo>& frames, uint64_t first_offset) {
  ByteWriter w;
  w.put_varint(frames.size());
  uint64_t cursor = first_offset;
  for (const FrameInfo& f : frames) {
    w.put_u8(uint8_t(f.type));
    w.put_varint(f.index - f.reference);
    w.put_varint(f.vertex_count);
    w.put_varint(f.triangle_count);
    w.put_varint(f.offset - cursor);
    w.put_varint(f.size);
    cursor = f.offset + f.size;
  }
  return encode_chunk(kChunkFrameIndex, w.bytes());
}

Status check_sequence_header(const SequenceHeader& h) {
  if (h.frame_rate_den == 0) return invalid_argument("frame_rate_den must not be 0");
  if (h.quantization_bits > kMaxQuantizationBits)
    return invalid_argument("quantization_bits " + std::to_string(h.quantization_bits) +
                            " above " + std::to_string(kMaxQuantizationBits));
  if (h.compression_level > kMaxCompressionLevel)
    return invalid_argument("compression_level " + std::to_string(h.compression_level) +
                            " above " + std::to_string(kMaxCompressionLevel));
  if (h.encoder.size() > kMaxEncoderBytes || !is_valid_utf8(h.encoder))
    return invalid_argument("encoder must be UTF-8 of at most 255 bytes");
  if (h.settings.size() > kMaxSettingsBytes || !is_valid_utf8(h.settings))
    return invalid_argument("settings must be UTF-8 of at most 65535 bytes");
  return Status();
}

Status check_bbox(const std::array<float, 3>& lo, const std::array<float, 3>& hi,
                  bool has_frames) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]))
      return invalid_argument("bounding box is not finite");
    if (has_frames && lo[i] > hi[i]) return invalid_argument("bounding box min above max");
  }
  return Status();
}

}  // namespace

ContainerWriter::ContainerWriter(ByteSink* sink, const Limits& limits)
    : sink_(sink), limits_(limits) {}

Status ContainerWriter::check_state(State wanted, const char* call) const {
  if (state_ == wanted) return Status();
  if (state_ == State::kFailed)
    return internal_error(std::string(call) + ": the writer failed earlier");
  return internal_error(std::string(call) + ": called out of order");
}

Status ContainerWriter::write_or_fail(std::span<const uint8_t> bytes) {
  Status s = sink_->write(bytes.data(), bytes.size());
  if (!s.ok()) state_ = State::kFailed;
  return s;
}

Status ContainerWriter::write_chunk(uint8_t type, std::span<const uint8_t> body) {
  return write_or_fail(encode_chunk(type, body));
}

Status ContainerWriter::begin(const SequenceHeader& header) {
  MC_RETURN_IF_ERROR(check_state(State::kNew, "begin"));
  MC_RETURN_IF_ERROR(check_sequence_header(header));
  if (sink_->size() != 0) return invalid_argument("begin: the sink is not empty");
  header_ = header;
  header_.frame_count = 0;
  header_.bbox_min = {};
  header_.bbox_max = {};
  MC_RETURN_IF_ERROR(write_or_fail(encode_file_header(0)));  // patched at finish()
  const std::vector<uint8_t> chunk = encode_sequence_header(header_);
  sequence_header_offset_ = sink_->size();
  sequence_header_size_ = chunk.size();
  MC_RETURN_IF_ERROR(write_or_fail(chunk));
  state_ = State::kOpen;
  return Status();
}

Status ContainerWriter::check_frame(FrameType type, uint32_t reference, uint32_t vertex_count,
                                    uint32_t triangle_count, uint64_t payload_size) const {
  const uint64_t index = frames_.size();
  const std::string frame = "add_frame: frame " + std::to_string(index);
  if (type == FrameType::kKeyframe) {
    if (reference != index)
      return invalid_argument(frame + ": a keyframe must reference itself, not " +
                              std::to_string(reference));
  } else if (type == FrameType::kPredicted) {
    if (index == 0) return invalid_argument(frame + ": the first frame must be a keyframe");
    if (reference != index - 1)
      return invalid_argument(frame + ": a predicted frame must reference frame " +
                              std::to_string(index - 1) + ", not " + std::to_string(reference));
  } else {
    return invalid_argument(frame + ": unknown frame type " + std::to_string(int(type)));
  }
  if (index >= limits_.max_frames || index >= UINT32_MAX)
    return limit_exceeded(frame + ": more than " + std::to_string(limits_.max_frames) +
                          " frames");
  if (vertex_count > limits_.max_elements || triangle_count > limits_.max_elements)
    return limit_exceeded(frame + ": more than " + std::to_string(limits_.max_elements) +
                          " vertices or triangles");
  if (payload_size > limits_.max_frame_bytes)
    return limit_exceeded(frame + ": payload of " + std::to_string(payload_size) +
                          " bytes, limit " + std::to_string(limits_.max_frame_bytes));
  return Status();
}

Status ContainerWriter::add_frame(FrameType type, uint32_t reference, uint32_t vertex_count,
                                  uint32_t triangle_count, std::span<const uint8_t> payload,
                                  uint16_t payload_minor) {
  MC_RETURN_IF_ERROR(check_state(State::kOpen, "add_frame"));
  MC_RETURN_IF_ERROR(check_frame(type, reference, vertex_count, triangle_count, payload.size()));
  if (payload_minor > kFormatMinor)
    return invalid_argument("add_frame: a payload of format 1." + std::to_string(payload_minor) +
                            " (this writer writes 1." + std::to_string(kFormatMinor) + ")");
  const uint32_t index = uint32_t(frames_.size());
  // Type, body size and the four counts; then the payload and the CRC, written as they are
  // so that the payload is never copied.
  ByteWriter fields;
  fields.put_varint(index);
  fields.put_varint(index - reference);
  fields.put_varint(vertex_count);
  fields.put_varint(triangle_count);
  ByteWriter prefix;
  prefix.put_u8(type == FrameType::kKeyframe ? kChunkKeyframe : kChunkPredictedFrame);
  prefix.put_varint(fields.size() + payload.size());
  prefix.put_bytes(fields.bytes());
  const uint64_t chunk_size = prefix.size() + payload.size() + kChunkCrcSize;
  if (chunk_size > limits_.max_frame_bytes)
    return limit_exceeded("add_frame: frame " + std::to_string(index) + " chunk is " +
                          std::to_string(chunk_size) + " bytes, limit " +
                          std::to_string(limits_.max_frame_bytes));
  uint8_t crc[kChunkCrcSize];
  store_le32(crc, crc32c(payload.data(), payload.size(),
                         crc32c(prefix.bytes().data(), prefix.size())));
  const FrameInfo info{index, type, reference, vertex_count, triangle_count, sink_->size(),
                       chunk_size};
  MC_RETURN_IF_ERROR(write_or_fail(prefix.bytes()));
  MC_RETURN_IF_ERROR(write_or_fail(payload));
  MC_RETURN_IF_ERROR(write_or_fail(crc));
  frames_.push_back(info);
  const uint16_t type_minor = type == FrameType::kPredicted ? kMinorPredictedFrames : 0;
  minor_ = std::max({minor_, type_minor, payload_minor});
  return Status();
}

Status ContainerWriter::set_metadata(std::string json) {
  if (state_ == State::kFinished || state_ == State::kFailed)
    return internal_error("set_metadata: the stream is already finished");
  if (json.size() > limits_.max_metadata_bytes)
    return limit_exceeded("set_metadata: " + std::to_string(json.size()) + " bytes, limit " +
                          std::to_string(limits_.max_metadata_bytes));
  if (!is_valid_utf8(json)) return invalid_argument("set_metadata: text is not UTF-8");
  metadata_ = std::move(json);
  return Status();
}

Status ContainerWriter::finish(const std::array<float, 3>& bbox_min,
                               const std::array<float, 3>& bbox_max) {
  MC_RETURN_IF_ERROR(check_state(State::kOpen, "finish"));
  MC_RETURN_IF_ERROR(check_bbox(bbox_min, bbox_max, !frames_.empty()));
  const uint64_t frames_start = sequence_header_offset_ + sequence_header_size_;
  if (metadata_) {
    const auto* text = reinterpret_cast<const uint8_t*>(metadata_->data());
    MC_RETURN_IF_ERROR(write_chunk(kChunkMetadata, {text, metadata_->size()}));
  }
  const uint64_t index_offset = sink_->size();
  MC_RETURN_IF_ERROR(write_or_fail(encode_index(frames_, frames_start)));
  MC_RETURN_IF_ERROR(write_or_fail(encode_footer(index_offset)));

  header_.frame_count = uint32_t(frames_.size());
  header_.bbox_min = bbox_min;
  header_.bbox_max = bbox_max;
  const std::vector<uint8_t> patched = encode_sequence_header(header_);
  if (patched.size() != sequence_header_size_) {
    state_ = State::kFailed;
    return internal_error("finish: the sequence header changed size");
  }
  Status s = sink_->write_at(sequence_header_offset_, patched.data(), patched.size());
  if (s.ok() && minor_ != 0) {
    const std::vector<uint8_t> file_header = encode_file_header(minor_);
    s = sink_->write_at(0, file_header.data(), file_header.size());
  }
  state_ = s.ok() ? State::kFinished : State::kFailed;
  return s;
}

}  // namespace mc::fmt
