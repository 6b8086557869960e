// zstd helpers for payloads inside .mcs chunks (the codec's predicted-frame payloads).
// Decompression is bounded: it never produces or allocates more than the caller's limit, and
// the zstd window it accepts is capped to match (spec/FORMAT.md, "Limits").
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "base/status.h"

namespace mc::fmt {

// One zstd frame with its content size recorded. `level` must lie in zstd's range
// (ZSTD_minCLevel() .. ZSTD_maxCLevel(), e.g. -7 .. 22); otherwise kInvalidArgument.
StatusOr<std::vector<uint8_t>> zstd_compress(std::span<const uint8_t> input, int level);

// Decompresses exactly one zstd frame. Fails with kLimitExceeded when the output would exceed
// `max_output` bytes (or the frame needs a larger window than such an output can use), and
// with kCorruptStream when the input is not exactly one well-formed frame.
StatusOr<std::vector<uint8_t>> zstd_decompress(std::span<const uint8_t> input,
                                               uint64_t max_output);

}  // namespace mc::fmt
