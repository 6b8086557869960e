// What the .mcs writer and reader both need: magic numbers, chunk type ids and the sizes of
// the fixed structures (spec/FORMAT.md, "File structure" and "Chunks"). Private to format/.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace mc::fmt::layout {

// File header: magic, major u16, minor u16, flags u32, CRC32C of the first 12 bytes.
inline constexpr std::array<uint8_t, 4> kFileMagic = {0x89, 'M', 'C', 'S'};
inline constexpr size_t kFileHeaderSize = 16;
// Footer: index offset u64, magic, CRC32C of the first 12 bytes.
inline constexpr std::array<uint8_t, 4> kFooterMagic = {'S', 'C', 'M', 0x89};
inline constexpr size_t kFooterSize = 16;

// The first minor version with predicted frames (chunk type 0x03, index frame type 1). A
// writer stamps this minor only on streams that hold a predicted frame.
inline constexpr uint16_t kMinorPredictedFrames = 1;

// Chunk type ids. 0x00-0x7F must be understood (unknown ones: kUnsupportedVersion);
// 0x80-0xFF may be skipped by a decoder that does not know them.
inline constexpr uint8_t kChunkSequenceHeader = 0x01;
inline constexpr uint8_t kChunkKeyframe = 0x02;
inline constexpr uint8_t kChunkPredictedFrame = 0x03;  // since 1.1
inline constexpr uint8_t kChunkMetadata = 0x04;
inline constexpr uint8_t kChunkFrameIndex = 0x05;
inline constexpr uint8_t kFirstSkippableChunk = 0x80;

// A chunk is type u8, body size varint, body, CRC32C u32 (over type, size and body).
inline constexpr size_t kChunkCrcSize = 4;
inline constexpr size_t kMaxChunkPrefix = 1 + 10;  // type + longest varint
inline constexpr size_t kMinChunkSize = 1 + 1 + kChunkCrcSize;

// Sequence header body: 42 fixed bytes (frame_count first, then the bbox at byte 12, both
// patched at finish), then the two length-prefixed strings.
inline constexpr size_t kSequenceHeaderFixedSize = 42;
inline constexpr uint64_t kMaxSequenceHeaderBody = uint64_t(1) << 20;

// Frame chunk body: frame number, reference distance, vertex and triangle counts (varints,
// at most 5 bytes each), then the payload.
inline constexpr size_t kMaxFramePrefix = 4 * 5;
inline constexpr size_t kMinFrameChunkSize = 1 + 1 + 4 + kChunkCrcSize;

// Frame index entry: type u8, reference distance, vertex count, triangle count (varint32),
// gap before the chunk, chunk size (varint64).
inline constexpr size_t kMinIndexEntrySize = 6;
inline constexpr size_t kMaxIndexEntrySize = 1 + 3 * 5 + 2 * 10;

// Largest values of the sequence header's coding parameters.
inline constexpr uint8_t kMaxQuantizationBits = 30;
inline constexpr uint8_t kMaxCompressionLevel = 10;

inline bool is_skippable_chunk(uint8_t type) { return type >= kFirstSkippableChunk; }

// "0x02 (keyframe)" for messages.
inline std::string chunk_type_name(uint8_t type) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string s = "0x";
  s += kHex[type >> 4];
  s += kHex[type & 15];
  switch (type) {
    case kChunkSequenceHeader: return s + " (sequence header)";
    case kChunkKeyframe: return s + " (keyframe)";
    case kChunkPredictedFrame: return s + " (predicted frame)";
    case kChunkMetadata: return s + " (metadata)";
    case kChunkFrameIndex: return s + " (frame index)";
    default: return s + (is_skippable_chunk(type) ? " (skippable)" : " (must-understand)");
  }
}

}  // namespace mc::fmt::layout
