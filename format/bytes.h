// Little-endian fixed-width integers, IEEE-754 floats and unsigned LEB128 varints: the
// primitive encodings of every .mcs structure (spec/FORMAT.md, "Conventions"), shared by the
// container and the codec's payloads.
//
// ByteWriter appends to a growable buffer. ByteReader reads from a span and never reads past
// its end: every read returns a Status (kCorruptStream) naming the offset and what was
// expected when the bytes run out or a varint is malformed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace mc::fmt {

// The most bytes an unsigned LEB128 varint of a 32-bit and a 64-bit value can take.
inline constexpr size_t kMaxVarint32Bytes = 5;
inline constexpr size_t kMaxVarint64Bytes = 10;

// Number of bytes the LEB128 encoding of `value` takes (1 to 10).
size_t varint_size(uint64_t value);

// ZigZag mapping of signed to unsigned integers (0, -1, 1, -2, ... -> 0, 1, 2, 3, ...), so that
// small negative values get short varints (as in Protocol Buffers' sint64).
constexpr uint64_t zigzag_encode(int64_t value) {
  return (uint64_t(value) << 1) ^ (value < 0 ? ~uint64_t(0) : 0);
}
constexpr int64_t zigzag_decode(uint64_t value) {
  return int64_t(value >> 1) ^ -int64_t(value & 1);
}

// Stores and loads little-endian integers at `p` (no bounds check: the caller owns the size).
void store_le16(uint8_t* p, uint16_t value);
void store_le32(uint8_t* p, uint32_t value);
void store_le64(uint8_t* p, uint64_t value);
uint16_t load_le16(const uint8_t* p);
uint32_t load_le32(const uint8_t* p);
uint64_t load_le64(const uint8_t* p);

// True when `bytes` is well-formed UTF-8 (RFC 3629: no overlong forms, no surrogates, no code
// point above U+10FFFF).
bool is_valid_utf8(std::span<const uint8_t> bytes);
bool is_valid_utf8(std::string_view text);

// Appends encoded values to a byte vector.
class ByteWriter {
 public:
  ByteWriter() = default;

  void put_u8(uint8_t value) { bytes_.push_back(value); }
  void put_u16(uint16_t value);
  void put_u32(uint32_t value);
  void put_u64(uint64_t value);
  void put_f32(float value);  // IEEE-754 binary32, little-endian
  // Canonical (shortest) unsigned LEB128.
  void put_varint(uint64_t value);
  // ZigZag, then varint.
  void put_svarint(int64_t value) { put_varint(zigzag_encode(value)); }
  void put_bytes(std::span<const uint8_t> bytes);
  void put_bytes(std::string_view bytes);

  // Overwrites four bytes already written at `offset` (asserts they exist).
  void patch_u32(size_t offset, uint32_t value);

  size_t size() const { return bytes_.size(); }
  std::span<const uint8_t> bytes() const { return bytes_; }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

// Reads encoded values from a span, front to back, with bounds checks.
class ByteReader {
 public:
  // `base_offset` is the position of `bytes[0]` in the enclosing stream; error messages report
  // offsets relative to it so they point into the file.
  explicit ByteReader(std::span<const uint8_t> bytes, uint64_t base_offset = 0)
      : bytes_(bytes), base_offset_(base_offset) {}

  StatusOr<uint8_t> read_u8();
  StatusOr<uint16_t> read_u16();
  StatusOr<uint32_t> read_u32();
  StatusOr<uint64_t> read_u64();
  StatusOr<float> read_f32();
  // Unsigned LEB128. Rejects encodings longer than the value needs (non-canonical), longer
  // than 10 bytes, or whose value does not fit 64 bits.
  StatusOr<uint64_t> read_varint();
  // As read_varint(), and the value must fit 32 bits.
  StatusOr<uint32_t> read_varint32();
  // A ZigZag varint (see put_svarint).
  StatusOr<int64_t> read_svarint();
  // A view of the next `n` bytes (valid while the underlying bytes are).
  StatusOr<std::span<const uint8_t>> read_bytes(uint64_t n);
  Status skip(uint64_t n);

  size_t position() const { return pos_; }
  // Offset of the next byte in the enclosing stream.
  uint64_t stream_offset() const { return base_offset_ + pos_; }
  size_t remaining() const { return bytes_.size() - pos_; }
  bool at_end() const { return pos_ == bytes_.size(); }

 private:
  Status truncated(std::string_view what, uint64_t needed) const;

  std::span<const uint8_t> bytes_;
  uint64_t base_offset_ = 0;
  size_t pos_ = 0;
};

}  // namespace mc::fmt
