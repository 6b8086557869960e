// bench_decode: decode speed of an existing .mcs stream against per-frame Draco, without
// encoding anything with the matcher (mcbench's full run takes minutes on tvmc-collision).
// It decodes STREAM in memory (best of --runs), Draco-encodes each decoded frame (or, with
// --original, each frame of the sequence the stream was encoded from, as mcbench does) at the
// stream's qp and cl, and decodes those payloads the same way. It also reports the keyframes' and
// predicted frames' shares of the stream's decode time. mcbench, which uses the original frames for
// Draco, stays the reference for the decode target; this tool is for iterating on the decoder.
//
// Usage: bench_decode [--runs N] [--stream-only] [--original FRAMES] [--per-frame] STREAM.mcs
//   --stream-only: no Draco side, for profiling the decoder alone.
//   --original FRAMES: Draco side from these frames (a directory, glob or pattern).
//   --per-frame: also a table of each predicted frame: what its payload holds and its decoding
//     time from its decoded reference (best of --runs) against Draco's decoding of the same
//     decoded frame, to find the kind of frame where the decoder is slow.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "codec/decoder.h"
#include "codec/frame_source.h"
#include "codec/keyframe_codec.h"
#include "codec/mesh_io.h"
#include "codec/predicted_frame.h"
#include "format/byte_io.h"
#include "format/file_io.h"

namespace {

using namespace mc;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct StreamTimes {
  double total = std::numeric_limits<double>::infinity();
  double keyframes = 0, predicted = 0;  // of the fastest run
};

StatusOr<StreamTimes> time_stream(const std::vector<uint8_t>& stream, int runs,
                                  std::vector<Mesh>* frames) {
  StreamTimes best;
  for (int r = 0; r < runs; ++r) {
    auto source = std::make_unique<fmt::MemorySource>(stream);
    StreamTimes t;
    const auto start = Clock::now();
    MC_ASSIGN_OR_RETURN(Decoder decoder, Decoder::open(std::move(source)));
    std::vector<Mesh> out;
    for (uint32_t f = 0; f < decoder.frame_count(); ++f) {
      const auto frame_start = Clock::now();
      MC_ASSIGN_OR_RETURN(Mesh m, decoder.decode_frame(f));
      const double s = seconds_since(frame_start);
      (decoder.frames()[f].type == fmt::FrameType::kKeyframe ? t.keyframes : t.predicted) += s;
      out.push_back(std::move(m));
    }
    t.total = seconds_since(start);
    if (t.total < best.total) best = t;
    *frames = std::move(out);
  }
  return best;
}

// Best of `runs` timings of `f`, in microseconds.
template <class F>
double best_us(int runs, F f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < runs; ++r) {
    const auto start = Clock::now();
    if (!f()) return -1;
    best = std::min(best, seconds_since(start));
  }
  return best * 1e6;
}

int per_frame(const std::vector<uint8_t>& stream, int runs) {
  auto decoder = Decoder::open(std::make_unique<fmt::MemorySource>(stream));
  if (!decoder.ok()) return 2;
  const fmt::SequenceHeader& header = decoder->header();
  KeyframeSettings ks;
  ks.quantization_bits = header.quantization_bits;
  ks.compression_level = header.compression_level;
  std::printf("frame  bytes patches residuals splits remainder strip  decode_us draco_us  ratio\n");
  double sum = 0, draco_sum = 0;
  DecodedFrame reference;
  for (uint32_t f = 0; f < decoder->frame_count(); ++f) {
    auto state = decoder->decode_frame_state(f);
    auto payload = decoder->frame_payload(f);
    if (!state.ok() || !payload.ok()) return 2;
    if (decoder->frames()[f].type == fmt::FrameType::kPredicted) {
      const uint16_t minor = decoder->format_minor();
      auto parsed = parse_predicted_frame(*payload, reference.mesh, UINT32_MAX, minor);
      auto draco = encode_keyframe(state->mesh, ks);
      if (!parsed.ok() || !draco.ok()) return 2;
      const double us = best_us(runs, [&] {
        return decode_predicted_frame(*payload, reference, header.quantization_bits, UINT32_MAX,
                                      minor)
            .ok();
      });
      const double draco_us = best_us(runs, [&] { return decode_keyframe(*draco).ok(); });
      sum += us, draco_sum += draco_us;
      std::printf("%5u %6zu %7zu %9zu %6zu %9zu %5u %10.0f %8.0f %6.2f\n", f, payload->size(),
                  parsed->patches.size(), parsed->residuals.size(), parsed->splits.size(),
                  parsed->remainder.size(), parsed->strip_triangles, us, draco_us, us / draco_us);
    }
    reference = std::move(*state);
  }
  std::printf("predicted frames: decode %.0f us / Draco %.0f us = %.3f\n", sum, draco_sum,
              sum / draco_sum);
  return 0;
}

int run(const std::string& path, int runs, bool stream_only, const std::string& original,
        bool frames_table) {
  auto stream = fmt::read_file(path);
  if (!stream.ok()) {
    std::fprintf(stderr, "bench_decode: %s\n", stream.status().to_string().c_str());
    return 2;
  }
  std::vector<Mesh> frames;
  auto times = time_stream(*stream, runs, &frames);
  if (!times.ok()) {
    std::fprintf(stderr, "bench_decode: %s: %s\n", path.c_str(),
                 times.status().to_string().c_str());
    return 2;
  }
  if (frames_table && per_frame(*stream, runs) != 0) {
    std::fprintf(stderr, "bench_decode: %s: the per-frame table failed\n", path.c_str());
    return 2;
  }
  if (stream_only) {
    std::printf("decode s: .mcs %.4f (keyframes %.4f, predicted %.4f)\n", times->total,
                times->keyframes, times->predicted);
    return 0;
  }
  auto source = std::make_unique<fmt::MemorySource>(*stream);
  auto decoder = Decoder::open(std::move(source));
  KeyframeSettings ks;
  ks.quantization_bits = decoder->header().quantization_bits;
  ks.compression_level = decoder->header().compression_level;
  if (!original.empty()) {
    auto files = expand_frame_inputs({original});
    if (!files.ok()) {
      std::fprintf(stderr, "bench_decode: %s\n", files.status().to_string().c_str());
      return 2;
    }
    frames.clear();
    for (const std::string& f : *files) {
      auto m = read_mesh(f);
      if (!m.ok()) {
        std::fprintf(stderr, "bench_decode: %s\n", m.status().to_string().c_str());
        return 2;
      }
      frames.push_back(std::move(*m));
    }
  }
  std::vector<std::vector<uint8_t>> payloads;
  uint64_t draco_bytes = 0;
  for (const Mesh& m : frames) {
    auto bytes = encode_keyframe(m, ks);
    if (!bytes.ok()) {
      std::fprintf(stderr, "bench_decode: draco: %s\n", bytes.status().to_string().c_str());
      return 2;
    }
    draco_bytes += bytes->size();
    payloads.push_back(std::move(*bytes));
  }
  double draco = std::numeric_limits<double>::infinity();
  for (int r = 0; r < runs; ++r) {
    const auto start = Clock::now();
    for (const auto& p : payloads) {
      auto m = decode_keyframe(p);
      if (!m.ok()) return 2;
    }
    draco = std::min(draco, seconds_since(start));
  }
  size_t keyframes = 0;
  for (const auto& f : decoder->frames()) keyframes += f.type == fmt::FrameType::kKeyframe;
  std::printf(
      "%s: %u frames (%zu keyframes), %zu bytes; per-frame Draco of the %s frames "
      "%llu bytes\n",
      path.c_str(), decoder->frame_count(), keyframes, stream->size(),
      original.empty() ? "decoded" : "original", (unsigned long long)draco_bytes);
  std::printf("decode s: .mcs %.4f (keyframes %.4f, predicted %.4f) / Draco %.4f = %.3f\n",
              times->total, times->keyframes, times->predicted, draco, times->total / draco);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20;
  bool stream_only = false, frames_table = false;
  std::string path, original;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (std::strcmp(argv[i], "--stream-only") == 0) {
      stream_only = true;
    } else if (std::strcmp(argv[i], "--per-frame") == 0) {
      frames_table = true;
    } else if (std::strcmp(argv[i], "--original") == 0 && i + 1 < argc) {
      original = argv[++i];
    } else if (path.empty() && argv[i][0] != '-') {
      path = argv[i];
    } else {
      std::fprintf(
          stderr,
          "usage: bench_decode [--runs N] [--stream-only] [--original FRAMES] [--per-frame] "
          "STREAM.mcs\n");
      return 1;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr,
                 "usage: bench_decode [--runs N] [--stream-only] [--original FRAMES] [--per-frame] "
                 "STREAM.mcs\n");
    return 1;
  }
  return run(path, runs, stream_only, original, frames_table);
}
