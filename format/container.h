// The .mcs container, format 1.2 (spec/FORMAT.md): a file header, a sequence header chunk,
// one chunk per frame (a keyframe, or since 1.1 a frame predicted from the one before it)
// holding the codec's opaque payload, an optional UTF-8 JSON metadata chunk, a frame index
// chunk, and a fixed-size footer pointing at the index, so any keyframe is found without
// scanning. Every chunk carries a CRC32C. A writer marks a stream with the oldest minor version
// its frames need (1.1 for predicted frames, 1.2 when a payload says it needs 1.2), so
// keyframe-only streams are 1.0 byte for byte.
//
// ContainerWriter writes a stream front to back into a ByteSink and patches the header when
// it finishes. ContainerReader opens a stream from a ByteSource, checks every count and offset
// against the bytes present and the caller's Limits before allocating, and reads frames on
// demand. Neither throws; bad input gives kCorruptStream, kUnsupportedVersion or
// kLimitExceeded with the offset and chunk at fault.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/status.h"
#include "format/byte_io.h"      // ByteSink, ByteSource and their implementations
#include "format/compression.h"  // zstd_compress, zstd_decompress

namespace mc::fmt {

// Version of the byte format (not of the library): a newer minor only adds chunks a decoder
// may skip, trailing fields it may ignore, or meanings for reserved types that an older
// decoder stops on (kUnsupportedVersion); a newer major is rejected. kFormatMinor is the
// newest minor this library reads and writes; the writer stamps a stream with the oldest minor
// that can hold it (1.0 without predicted frames, 1.1 with them, 1.2 to 1.7 when a payload needs
// it: the codec's range-coded residuals, its remainders welded by position, its derived seam
// fill, its coded strip, its labels coded by their neighbours, its labels by a flood).
inline constexpr uint16_t kFormatMajor = 1, kFormatMinor = 8;

enum class FrameType : uint8_t {
  kKeyframe = 0,   // payload is one Draco-encoded mesh
  kPredicted = 1,  // since 1.1: coded relative to the frame before it (index - 1); the
                   // payload is the codec's predicted-frame payload
};

// Longest sequence header strings (format rules, not caller limits).
inline constexpr size_t kMaxEncoderBytes = 255;
inline constexpr size_t kMaxSettingsBytes = 65535;

struct SequenceHeader {
  uint32_t frame_count = 0;                         // final value; patched at finish()
  uint32_t frame_rate_num = 0, frame_rate_den = 1;  // 0/1 = unknown; den is never 0
  std::array<float, 3> bbox_min{}, bbox_max{};      // union of all frames; patched at finish()
  uint8_t quantization_bits = 11;                   // --qp, 0..30 (0 = not quantized)
  uint8_t compression_level = 7;                    // --cl, 0..10
  uint32_t gop = 0;      // longest keyframe interval the encoder allowed (0 = all keyframes)
  std::string encoder;   // e.g. "meshcache 0.1.0", UTF-8, at most kMaxEncoderBytes
  std::string settings;  // encoder settings as compact JSON, UTF-8, at most kMaxSettingsBytes

  bool operator==(const SequenceHeader&) const = default;
};

// One entry of the frame index.
struct FrameInfo {
  uint32_t index = 0;
  FrameType type = FrameType::kKeyframe;
  // The frame this one is coded from: index - 1 for a predicted frame, itself for a keyframe.
  uint32_t reference = 0;
  uint32_t vertex_count = 0, triangle_count = 0;
  uint64_t offset = 0, size = 0;  // of the whole frame chunk in the stream

  bool operator==(const FrameInfo&) const = default;
};

// Bounds a reader enforces (kLimitExceeded beyond them) and a writer refuses to exceed.
struct Limits {
  uint64_t max_frames = uint64_t(1) << 20;
  uint64_t max_frame_bytes = uint64_t(1) << 30;     // size of one frame chunk
  uint64_t max_metadata_bytes = uint64_t(16) << 20;  // metadata JSON text
  uint64_t max_elements = uint64_t(1) << 28;         // vertices or triangles of one frame
  // false skips every CRC32C check (like zstd's ZSTD_d_forceIgnoreChecksum): for fuzzing the
  // parser behind the checksums, or input already verified. Structure is checked regardless.
  bool verify_checksums = true;
};

class ContainerWriter {
 public:
  // `sink` must outlive the writer; the writer does not commit it (an AtomicFileSink is
  // committed by the caller after finish()).
  explicit ContainerWriter(ByteSink* sink, const Limits& limits = {});

  // Writes the file header and the sequence header (frame_count and bbox are placeholders
  // until finish()). Fails with kInvalidArgument on out-of-range fields or bad UTF-8.
  Status begin(const SequenceHeader& header);
  // Appends frame number frames().size(). A keyframe references itself; a predicted frame
  // references the frame before it and cannot be the first frame (kInvalidArgument otherwise).
  // `payload_minor` is the oldest minor version whose decoders read the payload (the codec
  // knows; 0 = whatever the frame type needs), at most kFormatMinor.
  Status add_frame(FrameType type, uint32_t reference, uint32_t vertex_count,
                   uint32_t triangle_count, std::span<const uint8_t> payload,
                   uint16_t payload_minor = 0);
  // Optional UTF-8 JSON text, written at finish(); a second call replaces the first.
  Status set_metadata(std::string json);
  // Writes metadata, the frame index and the footer, and patches frame_count and the bounding
  // box into the sequence header, and the minor version into the file header: the largest
  // payload_minor of the frames, and at least 1 when a predicted frame was written (else 0).
  Status finish(const std::array<float, 3>& bbox_min, const std::array<float, 3>& bbox_max);

  const std::vector<FrameInfo>& frames() const { return frames_; }

 private:
  enum class State { kNew, kOpen, kFinished, kFailed };

  Status check_state(State wanted, const char* call) const;
  Status check_frame(FrameType type, uint32_t reference, uint32_t vertex_count,
                     uint32_t triangle_count, uint64_t payload_size) const;
  Status write_or_fail(std::span<const uint8_t> bytes);
  Status write_chunk(uint8_t type, std::span<const uint8_t> body);

  ByteSink* sink_;
  Limits limits_;
  State state_ = State::kNew;
  SequenceHeader header_;
  uint64_t sequence_header_offset_ = 0;
  uint64_t sequence_header_size_ = 0;
  std::vector<FrameInfo> frames_;
  uint16_t minor_ = 0;  // the minor version the frames so far need
  std::optional<std::string> metadata_;
};

class ContainerReader {
 public:
  // Reads and checks the file header, footer, sequence header, frame index and every chunk
  // between frames (metadata, skippable chunks). Frame payloads are read by read_frame().
  static StatusOr<ContainerReader> open(std::unique_ptr<ByteSource> source,
                                        const Limits& limits = {});
  // open() over a FileSource for `path` (reads only the parts it needs; kIoError when the
  // file cannot be opened).
  static StatusOr<ContainerReader> open_file(const std::string& path,
                                             const Limits& limits = {});

  // The stream's minor version as stored (it may be newer than kFormatMinor).
  uint16_t format_minor() const { return format_minor_; }
  const SequenceHeader& header() const { return header_; }
  const std::vector<FrameInfo>& frames() const { return frames_; }
  const std::optional<std::string>& metadata() const { return metadata_; }

  // The payload of frame `index`, after checking its chunk's CRC and that the chunk (its type
  // and four leading fields) matches its index entry. kInvalidArgument when `index` is out of
  // range.
  StatusOr<std::vector<uint8_t>> read_frame(uint32_t index);

  // The last keyframe at or before `index`, where decoding must start to reach `index`
  // (a predicted frame maps to the latest keyframe before it).
  // Indices past the end are clamped to the last frame; an empty sequence gives 0.
  uint32_t keyframe_at_or_before(uint32_t index) const;

 private:
  class Opener;  // the steps of open(), in container_reader.cpp

  ContainerReader() = default;

  std::unique_ptr<ByteSource> source_;
  Limits limits_;
  uint16_t format_minor_ = 0;
  SequenceHeader header_;
  std::vector<FrameInfo> frames_;
  std::vector<uint32_t> keyframe_before_;  // keyframe_at_or_before() of each frame
  std::optional<std::string> metadata_;
};

}  // namespace mc::fmt
