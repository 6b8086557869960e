// zstd compression and bounded decompression (see compression.h). Uses the streaming
// decoder so frames without a recorded content size are bounded too.
#include "format/compression.h"

#include <algorithm>
#include <bit>
#include <memory>
#include <string>

#include <zstd.h>
#include <zstd_errors.h>

namespace mc::fmt {
namespace {

struct DctxDeleter {
  void operator()(ZSTD_DCtx* ctx) const { ZSTD_freeDCtx(ctx); }
};
using DctxPtr = std::unique_ptr<ZSTD_DCtx, DctxDeleter>;

// The window a frame may ask for: no larger than its output can be (a window beyond the
// content size is never needed), between 1 MiB and 128 MiB.
int window_log_limit(uint64_t max_output) {
  const int needed = max_output <= 1 ? 0 : int(std::bit_width(max_output - 1));
  return std::clamp(needed, 20, 27);
}

Status zstd_failure(size_t code) {
  const ZSTD_ErrorCode e = ZSTD_getErrorCode(code);
  const std::string what = std::string("zstd: ") + ZSTD_getErrorName(code);
  if (e == ZSTD_error_frameParameter_windowTooLarge || e == ZSTD_error_memory_allocation)
    return limit_exceeded(what);
  return corrupt_stream(what);
}

// Capacity of the first output buffer: the recorded content size when present, otherwise a
// guess from the input size; always within max_output.
size_t initial_capacity(std::span<const uint8_t> input, uint64_t max_output) {
  const unsigned long long declared = ZSTD_getFrameContentSize(input.data(), input.size());
  uint64_t guess = uint64_t(input.size()) * 4 + 1024;
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != ZSTD_CONTENTSIZE_ERROR)
    guess = declared;
  return size_t(std::min<uint64_t>(std::max<uint64_t>(guess, 1), max_output));
}

}  // namespace

StatusOr<std::vector<uint8_t>> zstd_compress(std::span<const uint8_t> input, int level) {
  if (level < ZSTD_minCLevel() || level > ZSTD_maxCLevel())
    return invalid_argument("zstd level " + std::to_string(level) + " outside [" +
                            std::to_string(ZSTD_minCLevel()) + ", " +
                            std::to_string(ZSTD_maxCLevel()) + "]");
  std::vector<uint8_t> out(ZSTD_compressBound(input.size()));
  const size_t n = ZSTD_compress(out.data(), out.size(), input.data(), input.size(), level);
  if (ZSTD_isError(n)) return internal_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

StatusOr<std::vector<uint8_t>> zstd_decompress(std::span<const uint8_t> input,
                                               uint64_t max_output) {
  const unsigned long long declared = ZSTD_getFrameContentSize(input.data(), input.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) return corrupt_stream("zstd: not a zstd frame");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared > max_output)
    return limit_exceeded("zstd frame declares " + std::to_string(declared) +
                          " bytes, limit " + std::to_string(max_output));
  // One context per thread, reset for every frame: creating one allocates its ~160 KB
  // workspace, which cost more than decompressing a predicted frame's sections.
  thread_local DctxPtr ctx(ZSTD_createDCtx());
  if (!ctx) return internal_error("zstd: cannot create a decompression context");
  if (ZSTD_isError(ZSTD_DCtx_reset(ctx.get(), ZSTD_reset_session_and_parameters)))
    return internal_error("zstd: cannot reset the decompression context");
  const size_t set =
      ZSTD_DCtx_setParameter(ctx.get(), ZSTD_d_windowLogMax, window_log_limit(max_output));
  if (ZSTD_isError(set)) return internal_error("zstd: cannot set the window limit");

  std::vector<uint8_t> out(initial_capacity(input, max_output));
  ZSTD_inBuffer in{input.data(), input.size(), 0};
  size_t produced = 0;
  while (true) {
    ZSTD_outBuffer ob{out.data(), out.size(), produced};
    const size_t ret = ZSTD_decompressStream(ctx.get(), &ob, &in);
    if (ZSTD_isError(ret)) return zstd_failure(ret);
    produced = ob.pos;
    if (ret == 0) break;  // frame complete
    if (produced < out.size()) {
      if (in.pos == in.size) return corrupt_stream("zstd: truncated frame");
      continue;
    }
    if (out.size() >= max_output)
      return limit_exceeded("zstd frame decompresses to more than " +
                            std::to_string(max_output) + " bytes");
    out.resize(size_t(std::min<uint64_t>(max_output, uint64_t(out.size()) * 2)));
  }
  if (in.pos != in.size)
    return corrupt_stream("zstd: " + std::to_string(in.size - in.pos) +
                          " trailing bytes after the frame");
  if (declared != ZSTD_CONTENTSIZE_UNKNOWN && produced != declared)
    return corrupt_stream("zstd: frame size mismatch");
  out.resize(produced);
  return out;
}

}  // namespace mc::fmt
