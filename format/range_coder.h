// An adaptive binary range coder (spec/FORMAT.md, "Range decoder"): bits coded against
// adaptive probabilities, plus equiprobable "bypass" bits, into a byte string. The codec builds
// its context models on it (the predicted-frame residuals, codec/residual_coder.h).
//
// The design is the binary range coder of LZMA (Igor Pavlov, LZMA SDK, 1999-2009), itself
// after G. N. N. Martin, "Range encoding: an algorithm for removing redundancy from a
// digitised message" (1979): a 32-bit range, renormalized a byte at a time when it falls below
// 2^24, a 33-bit low with a one-byte cache and a count of pending 0xFF bytes to carry into;
// probabilities of a 0 bit in 1/4096 (12 bits, where LZMA has 11), adapted by 1/32 of the
// distance to 0 or 4096 after each bit (shift 5, as LZMA). Departures from LZMA: the first byte
// of LZMA's output, always 0, is not written, so the decoder starts by reading 4 bytes, not 5.
// Everything is integer arithmetic, so encoder and decoder agree on every machine.
//
// The decoder takes untrusted input. Past the end of its bytes it reads zeros and remembers
// that it did; finish() then reports the input as corrupt, as it does when bytes are left
// over (a well-formed input is consumed exactly: the decoder reads as many bytes as the
// encoder wrote). Each decoded bit costs a bounded amount of work (at most one byte read), and
// nothing is allocated, so a decoder driven by a caller's symbol count always terminates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"

namespace mc::fmt {

// An adaptive probability: the chance that the next bit is 0, in units of 1/4096. Starts at
// 1/2 and stays within [31, 4065] / 4096, so neither bit ever becomes free or impossible.
struct BitModel {
  static constexpr int kBits = 12;
  static constexpr uint32_t kOne = uint32_t(1) << kBits;  // probability 1
  static constexpr int kShift = 5;                        // adaptation rate 1/32
  uint16_t p0 = uint16_t(kOne / 2);

  // Moves p0 1/32 of the way towards 4096 after a 0, towards 0 after a 1.
  void update(int bit) {
    if (bit == 0)
      p0 = uint16_t(p0 + ((kOne - p0) >> kShift));
    else
      p0 = uint16_t(p0 - (p0 >> kShift));
  }
};

// Both coders renormalize (shift out a byte) while the range is below 2^24.
inline constexpr uint32_t kRangeCoderTop = uint32_t(1) << 24;

class RangeEncoder {
 public:
  // Codes `bit` (0 or 1) with `model`'s probability, then adapts the model.
  void encode_bit(BitModel& model, int bit);
  // Codes the low `count` bits of `value` (0 <= count <= 32), most significant first, each
  // with probability 1/2.
  void encode_bypass(uint32_t value, int count);
  // Flushes the coder and returns its bytes; the encoder is then empty again. At least 4
  // bytes whenever a bit was coded, none when nothing was.
  std::vector<uint8_t> finish();

 private:
  void shift_low();
  void normalize();

  uint64_t low_ = 0;             // 33 bits: bit 32 is a carry into the bytes not yet written
  uint32_t range_ = 0xFFFFFFFF;
  uint8_t cache_ = 0;            // the last byte shifted out of low_, not yet written
  uint64_t pending_ = 1;         // cache_ plus the 0xFF bytes after it, all waiting for a carry
  bool first_ = true;            // the first byte (always 0) is dropped
  bool coded_ = false;
  std::vector<uint8_t> out_;
};

class RangeDecoder {
 public:
  // Reads the first 4 bytes of `bytes` (zeros past its end). `bytes` must outlive the decoder.
  explicit RangeDecoder(std::span<const uint8_t> bytes);

  // Inline (below): the decoder's hot path.
  int decode_bit(BitModel& model);
  // `count` (0 <= count <= 32) bypass bits, most significant first.
  uint32_t decode_bypass(int count);

  // kCorruptStream unless the decoder read exactly its input: not past its end (a truncated
  // or damaged input) and not less (bytes after the coded bits).
  Status finish() const;

 private:
  uint8_t next_byte();
  void normalize();

  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
  uint64_t overrun_ = 0;  // bytes read past the end (as zeros)
  uint32_t range_ = 0xFFFFFFFF;
  uint32_t code_ = 0;
};

inline uint8_t RangeDecoder::next_byte() {
  if (pos_ < bytes_.size()) return bytes_[pos_++];
  ++overrun_;
  return 0;
}

inline void RangeDecoder::normalize() {
  // At most once per bit: a coded bit leaves range >= 2^24 / 4096 * 31 > 2^16, a bypass bit
  // 2^23.
  while (range_ < kRangeCoderTop) {
    range_ <<= 8;
    code_ = (code_ << 8) | next_byte();
  }
}

inline int RangeDecoder::decode_bit(BitModel& model) {
  const uint32_t bound = (range_ >> BitModel::kBits) * model.p0;
  int bit;
  if (code_ < bound) {
    range_ = bound;
    bit = 0;
  } else {
    code_ -= bound;
    range_ -= bound;
    bit = 1;
  }
  model.update(bit);
  normalize();
  return bit;
}

}  // namespace mc::fmt
