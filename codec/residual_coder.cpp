#include "codec/residual_coder.h"

#include <bit>
#include <cassert>

namespace mc {
namespace {

// Exp-Golomb prefixes longer than this are corrupt: 32 covers every escape below 2^33 - 1,
// past the largest one an int32 residual needs.
constexpr int kMaxEscapePrefix = 32;

}  // namespace

void ResidualEncoder::put(int64_t delta, const ResidualContext& context) {
  assert(delta >= -kMaxResidualDelta && delta <= kMaxResidualDelta);
  const int k = context.component;
  coder_.encode_bit(models_.zero[k][context.zero], delta != 0);
  if (delta == 0) return;
  coder_.encode_bit(models_.sign[k][context.sign], delta < 0);
  const uint64_t rest = uint64_t(delta < 0 ? -delta : delta) - 1;
  for (int bin = 0; bin < kUnaryBins; ++bin) {
    const bool more = rest > uint64_t(bin);
    coder_.encode_bit(models_.magnitude[k][bin], more);
    if (!more) return;
  }
  // Escape: rest - kUnaryBins as order-0 Exp-Golomb, v = escape + 1 = 1 followed by n bits:
  // n ones, a zero, then those n bits.
  const uint64_t v = rest - uint64_t(kUnaryBins) + 1;
  const int n = int(std::bit_width(v)) - 1;
  for (int i = 0; i < n; ++i) coder_.encode_bypass(1, 1);
  coder_.encode_bypass(0, 1);
  coder_.encode_bypass(uint32_t(v & ((uint64_t(1) << n) - 1)), n);
}

StatusOr<int64_t> ResidualDecoder::get(const ResidualContext& context) {
  const int k = context.component;
  if (coder_.decode_bit(models_.zero[k][context.zero]) == 0) return int64_t(0);
  const bool negative = coder_.decode_bit(models_.sign[k][context.sign]) != 0;
  uint64_t rest = 0;
  while (rest < uint64_t(kUnaryBins) && coder_.decode_bit(models_.magnitude[k][rest]) != 0)
    ++rest;
  if (rest == uint64_t(kUnaryBins)) {
    int n = 0;
    while (coder_.decode_bypass(1) != 0)
      if (++n > kMaxEscapePrefix)
        return corrupt_stream("residual escape longer than " +
                              std::to_string(kMaxEscapePrefix) + " bits");
    const uint64_t v = (uint64_t(1) << n) | coder_.decode_bypass(n);
    rest += v - 1;
  }
  const int64_t magnitude = int64_t(rest) + 1;
  return negative ? -magnitude : magnitude;
}

}  // namespace mc
