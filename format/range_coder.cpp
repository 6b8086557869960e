#include "format/range_coder.h"

#include <cassert>
#include <string>

namespace mc::fmt {

// ---- Encoder ------------------------------------------------------------------------------
//
// The coded value is a number inside the first interval [0, 2^32 - 1) / 2^32, a fraction below
// 1, so the byte above the first 32-bit window (LZMA's first output byte) is 0 even after
// every carry: it is dropped.

void RangeEncoder::shift_low() {
  // The top byte of the 32-bit window is final unless it is 0xFF and no carry came: then it
  // joins the pending run, which a later carry turns into (cache + 1), 0x00, ..., 0x00.
  if (uint32_t(low_) < 0xFF000000u || (low_ >> 32) != 0) {
    const uint8_t carry = uint8_t(low_ >> 32);
    uint8_t byte = cache_;
    do {
      const uint8_t out = uint8_t(byte + carry);
      if (first_) {
        assert(out == 0);
        first_ = false;
      } else {
        out_.push_back(out);
      }
      byte = 0xFF;
    } while (--pending_ != 0);
    cache_ = uint8_t(low_ >> 24);
  }
  ++pending_;
  low_ = (low_ & 0x00FFFFFFu) << 8;
}

void RangeEncoder::normalize() {
  while (range_ < kRangeCoderTop) {
    range_ <<= 8;
    shift_low();
  }
}

void RangeEncoder::encode_bit(BitModel& model, int bit) {
  coded_ = true;
  const uint32_t bound = (range_ >> BitModel::kBits) * model.p0;
  if (bit == 0) {
    range_ = bound;
  } else {
    low_ += bound;
    range_ -= bound;
  }
  model.update(bit);
  normalize();
}

void RangeEncoder::encode_bypass(uint32_t value, int count) {
  assert(count >= 0 && count <= 32);
  for (int i = count - 1; i >= 0; --i) {
    coded_ = true;
    range_ >>= 1;
    if ((value >> i) & 1) low_ += range_;
    normalize();
  }
}

std::vector<uint8_t> RangeEncoder::finish() {
  std::vector<uint8_t> out;
  if (coded_) {
    // Five shifts push the whole window (and the cache) out; the decoder reads exactly these
    // bytes.
    for (int i = 0; i < 5; ++i) shift_low();
    out = std::move(out_);
  }
  *this = RangeEncoder();
  return out;
}

// ---- Decoder ------------------------------------------------------------------------------

RangeDecoder::RangeDecoder(std::span<const uint8_t> bytes) : bytes_(bytes) {
  for (int i = 0; i < 4; ++i) code_ = (code_ << 8) | next_byte();
}

uint32_t RangeDecoder::decode_bypass(int count) {
  assert(count >= 0 && count <= 32);
  uint32_t value = 0;
  for (int i = 0; i < count; ++i) {
    range_ >>= 1;
    uint32_t bit = 0;
    if (code_ >= range_) {
      code_ -= range_;
      bit = 1;
    }
    value = (value << 1) | bit;
    normalize();
  }
  return value;
}

Status RangeDecoder::finish() const {
  if (overrun_ != 0)
    return corrupt_stream("range-coded data of " + std::to_string(bytes_.size()) +
                          " bytes ends early (" + std::to_string(overrun_) +
                          " more bytes needed)");
  if (pos_ != bytes_.size())
    return corrupt_stream("range-coded data: " + std::to_string(bytes_.size() - pos_) +
                          " bytes after the last coded bit");
  return Status();
}

}  // namespace mc::fmt
