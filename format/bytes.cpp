// Little-endian integers, floats, LEB128 varints and UTF-8 validation (see bytes.h).
#include "format/bytes.h"

#include <bit>
#include <cassert>
#include <cstring>

namespace mc::fmt {

size_t varint_size(uint64_t value) {
  size_t n = 1;
  while (value >= 0x80) {
    value >>= 7;
    ++n;
  }
  return n;
}

void store_le16(uint8_t* p, uint16_t value) {
  p[0] = uint8_t(value);
  p[1] = uint8_t(value >> 8);
}

void store_le32(uint8_t* p, uint32_t value) {
  for (int i = 0; i < 4; ++i) p[i] = uint8_t(value >> (8 * i));
}

void store_le64(uint8_t* p, uint64_t value) {
  for (int i = 0; i < 8; ++i) p[i] = uint8_t(value >> (8 * i));
}

uint16_t load_le16(const uint8_t* p) { return uint16_t(p[0] | (p[1] << 8)); }

uint32_t load_le32(const uint8_t* p) {
  uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

uint64_t load_le64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

namespace {

// Length of the UTF-8 sequence that starts with `lead`, or 0 when `lead` cannot start one.
size_t utf8_sequence_length(uint8_t lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xC2 && lead <= 0xDF) return 2;
  if (lead >= 0xE0 && lead <= 0xEF) return 3;
  if (lead >= 0xF0 && lead <= 0xF4) return 4;
  return 0;  // continuation byte, overlong 2-byte lead (C0, C1) or above U+10FFFF (F5..FF)
}

// Bounds of the second byte for a lead byte (RFC 3629, section 4), excluding overlong forms,
// UTF-16 surrogates and code points above U+10FFFF.
bool second_byte_ok(uint8_t lead, uint8_t b) {
  switch (lead) {
    case 0xE0: return b >= 0xA0 && b <= 0xBF;
    case 0xED: return b >= 0x80 && b <= 0x9F;
    case 0xF0: return b >= 0x90 && b <= 0xBF;
    case 0xF4: return b >= 0x80 && b <= 0x8F;
    default: return b >= 0x80 && b <= 0xBF;
  }
}

}  // namespace

bool is_valid_utf8(std::span<const uint8_t> bytes) {
  size_t i = 0;
  while (i < bytes.size()) {
    const uint8_t lead = bytes[i];
    const size_t n = utf8_sequence_length(lead);
    if (n == 0 || n > bytes.size() - i) return false;
    if (n > 1 && !second_byte_ok(lead, bytes[i + 1])) return false;
    for (size_t k = 2; k < n; ++k)
      if ((bytes[i + k] & 0xC0) != 0x80) return false;
    i += n;
  }
  return true;
}

bool is_valid_utf8(std::string_view text) {
  return is_valid_utf8(
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

void ByteWriter::put_u16(uint16_t value) {
  uint8_t b[2];
  store_le16(b, value);
  bytes_.insert(bytes_.end(), b, b + 2);
}

void ByteWriter::put_u32(uint32_t value) {
  uint8_t b[4];
  store_le32(b, value);
  bytes_.insert(bytes_.end(), b, b + 4);
}

void ByteWriter::put_u64(uint64_t value) {
  uint8_t b[8];
  store_le64(b, value);
  bytes_.insert(bytes_.end(), b, b + 8);
}

void ByteWriter::put_f32(float value) { put_u32(std::bit_cast<uint32_t>(value)); }

void ByteWriter::put_varint(uint64_t value) {
  while (value >= 0x80) {
    bytes_.push_back(uint8_t(value | 0x80));
    value >>= 7;
  }
  bytes_.push_back(uint8_t(value));
}

void ByteWriter::put_bytes(std::span<const uint8_t> bytes) {
  bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
}

void ByteWriter::put_bytes(std::string_view bytes) {
  bytes_.insert(bytes_.end(), bytes.begin(), bytes.end());
}

void ByteWriter::patch_u32(size_t offset, uint32_t value) {
  assert(offset + 4 <= bytes_.size());
  store_le32(bytes_.data() + offset, value);
}

Status ByteReader::truncated(std::string_view what, uint64_t needed) const {
  return corrupt_stream("offset " + std::to_string(stream_offset()) + ": truncated " +
                        std::string(what) + " (needs " + std::to_string(needed) +
                        " bytes, " + std::to_string(remaining()) + " left)");
}

StatusOr<uint8_t> ByteReader::read_u8() {
  if (remaining() < 1) return truncated("u8", 1);
  return bytes_[pos_++];
}

StatusOr<uint16_t> ByteReader::read_u16() {
  if (remaining() < 2) return truncated("u16", 2);
  const uint16_t v = load_le16(bytes_.data() + pos_);
  pos_ += 2;
  return v;
}

StatusOr<uint32_t> ByteReader::read_u32() {
  if (remaining() < 4) return truncated("u32", 4);
  const uint32_t v = load_le32(bytes_.data() + pos_);
  pos_ += 4;
  return v;
}

StatusOr<uint64_t> ByteReader::read_u64() {
  if (remaining() < 8) return truncated("u64", 8);
  const uint64_t v = load_le64(bytes_.data() + pos_);
  pos_ += 8;
  return v;
}

StatusOr<float> ByteReader::read_f32() {
  MC_ASSIGN_OR_RETURN(const uint32_t bits, read_u32());
  return std::bit_cast<float>(bits);
}

StatusOr<uint64_t> ByteReader::read_varint() {
  const uint64_t start = stream_offset();
  uint64_t value = 0;
  for (size_t i = 0; i < kMaxVarint64Bytes; ++i) {
    if (pos_ >= bytes_.size()) return truncated("varint", i + 1);
    const uint8_t b = bytes_[pos_++];
    const uint64_t payload = b & 0x7Fu;
    // The tenth byte may only hold bit 63.
    if (i == kMaxVarint64Bytes - 1 && payload > 1)
      return corrupt_stream("offset " + std::to_string(start) + ": varint overflows 64 bits");
    value |= payload << (7 * i);
    if ((b & 0x80) == 0) {
      if (b == 0 && i > 0)
        return corrupt_stream("offset " + std::to_string(start) +
                              ": non-canonical varint (trailing zero byte)");
      return value;
    }
  }
  return corrupt_stream("offset " + std::to_string(start) + ": varint longer than 10 bytes");
}

StatusOr<uint32_t> ByteReader::read_varint32() {
  const uint64_t start = stream_offset();
  MC_ASSIGN_OR_RETURN(const uint64_t v, read_varint());
  if (v > UINT32_MAX)
    return corrupt_stream("offset " + std::to_string(start) + ": varint " + std::to_string(v) +
                          " does not fit 32 bits");
  return uint32_t(v);
}

StatusOr<int64_t> ByteReader::read_svarint() {
  MC_ASSIGN_OR_RETURN(const uint64_t v, read_varint());
  return zigzag_decode(v);
}

StatusOr<std::span<const uint8_t>> ByteReader::read_bytes(uint64_t n) {
  if (n > remaining()) return truncated("byte string", n);
  std::span<const uint8_t> out = bytes_.subspan(pos_, size_t(n));
  pos_ += size_t(n);
  return out;
}

Status ByteReader::skip(uint64_t n) {
  if (n > remaining()) return truncated("skipped bytes", n);
  pos_ += size_t(n);
  return Status();
}

}  // namespace mc::fmt
