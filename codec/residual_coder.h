// The context model of the predicted-frame residuals (format 1.2, spec/FORMAT.md "Residual
// coding"): how one residual delta (residual minus its prediction) becomes adaptive binary
// decisions for the range coder of format/range_coder.h, and which probability each decision
// uses.
//
// The binarization follows CABAC's for motion-vector differences (D. Marpe, H. Schwarz,
// T. Wiegand, "Context-based adaptive binary arithmetic coding in the H.264/AVC video
// compression standard", IEEE TCSVT 13(7), 2003, sec. III-A and III-B): a zero flag, a sign,
// then |delta| - 1 as truncated unary bins with one adaptive probability per bin, followed past
// kUnaryBins by an order-0 Exp-Golomb escape in bypass bits. The zero flag's context is the
// residual's component and how many of the neighbours its prediction averages had a nonzero
// delta (0, 1, 2 or more, or no neighbours at all); the sign's context is the component and the
// sign of the sum of those neighbours' deltas.
//
// Measured on the predicted frames 1-7 of `mccorpus static` as the 1.1 encoder chose their
// residuals (bench/bench_residuals): 851 bytes a frame, where 1.1's zstd varints took 944 and
// the order-0 entropy of the deltas is 889. Other designs, costed exactly (the ideal code
// length under the same adaptive models) on the same deltas, for the 7 frames together: one
// context per component 6295 bytes; zero flag by nonzero neighbours 6161, with the
// no-neighbour state 6159; plus the sign context 5949 (this design); zero flag by neighbour
// activity (sum of min(|delta|, 2)) 5957; magnitude bins also by "a neighbour has
// |delta| >= 2" 5937 (not worth its contexts); adaptation shift 4 6015, shift 6 5939 (but
// worse on tvmc-collision frames).
//
// Every delta with |delta| <= kMaxResidualDelta (the residuals are int32, so their differences
// all fit) codes and decodes exactly. The decoder's work per delta is bounded (at most
// 2 + kUnaryBins adaptive bins and 65 bypass bits) and it allocates nothing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"
#include "format/range_coder.h"

namespace mc {

inline constexpr int kUnaryBins = 8;
inline constexpr int64_t kMaxResidualDelta = (int64_t(1) << 32) - 1;
inline constexpr int kResidualComponents = 4;  // normal, vector x, y, z

// What the model knows of a delta before coding it: all from values decoded earlier.
struct ResidualContext {
  uint8_t component = 0;  // 0 for a normal-mode residual, 1 + c for vector component c
  uint8_t zero = 0;       // neighbours with a nonzero delta: 0, 1, 2 (2 or more); 3 = none
  uint8_t sign = 1;       // sum of the neighbours' deltas: 0 below zero, 1 zero, 2 above
};

// The context of a delta whose prediction averaged `neighbours` values, `nonzero` of them with
// a nonzero delta, whose deltas sum to `delta_sum`. `component` < kResidualComponents.
inline ResidualContext make_residual_context(int component, uint64_t neighbours,
                                             uint64_t nonzero, int64_t delta_sum) {
  ResidualContext c;
  c.component = uint8_t(component);
  c.zero = neighbours == 0 ? 3 : uint8_t(nonzero < 2 ? nonzero : 2);
  c.sign = delta_sum < 0 ? 0 : delta_sum == 0 ? 1 : 2;
  return c;
}

// The adaptive probabilities of one residual section; both sides start from the same state.
struct ResidualModels {
  fmt::BitModel zero[kResidualComponents][4];
  fmt::BitModel sign[kResidualComponents][3];
  fmt::BitModel magnitude[kResidualComponents][kUnaryBins];
};

class ResidualEncoder {
 public:
  // `delta` must satisfy |delta| <= kMaxResidualDelta.
  void put(int64_t delta, const ResidualContext& context);
  // The range coder's bytes; empty when nothing was put.
  std::vector<uint8_t> finish() { return coder_.finish(); }

 private:
  ResidualModels models_;
  fmt::RangeEncoder coder_;
};

class ResidualDecoder {
 public:
  // `bytes` must outlive the decoder.
  explicit ResidualDecoder(std::span<const uint8_t> bytes) : coder_(bytes) {}
  // The next delta; kCorruptStream for an escape longer than any delta the encoder writes.
  // The value may still be out of range for the residual it predicts: the caller checks.
  StatusOr<int64_t> get(const ResidualContext& context);
  // kCorruptStream unless the deltas used exactly the bytes given (fmt::RangeDecoder::finish).
  Status finish() const { return coder_.finish(); }

 private:
  ResidualModels models_;
  fmt::RangeDecoder coder_;
};

}  // namespace mc
