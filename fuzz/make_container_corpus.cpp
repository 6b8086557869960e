// Writes the seed corpus of the container fuzz target (fuzz/corpus/container): valid .mcs 1.0
// streams of a few shapes, plus truncated and bit-flipped copies, each under 4 KB.
//   make_container_corpus <output directory>
#include <cstdio>
#include <string>
#include <vector>

#include "format/container.h"

namespace {

using namespace mc::fmt;

std::vector<uint8_t> payload(uint32_t seed, size_t n) {
  std::vector<uint8_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = uint8_t((seed * 131 + i * 17) ^ (i >> 3));
  return p;
}

// A stream of `frames` keyframes with `size`-byte payloads; zstd-compressed payloads when
// `compressed`, metadata when `metadata` is non-empty.
std::vector<uint8_t> stream(uint32_t frames, size_t size, bool compressed,
                            const std::string& metadata) {
  MemorySink sink;
  ContainerWriter w(&sink);
  SequenceHeader h;
  h.frame_rate_num = 24;
  h.encoder = "meshcache 0.1.0";
  h.settings = R"({"qp":11,"cl":7})";
  if (!w.begin(h).ok()) return {};
  for (uint32_t i = 0; i < frames; ++i) {
    std::vector<uint8_t> p = payload(i, size);
    if (compressed) p = zstd_compress(p, 3).value();
    if (!w.add_frame(FrameType::kKeyframe, i, 8 * i, 12 * i, p).ok()) return {};
  }
  if (!metadata.empty() && !w.set_metadata(metadata).ok()) return {};
  if (!w.finish({-1, -1, -1}, {1, 1, 1}).ok()) return {};
  return sink.take();
}

bool save(const std::string& dir, const std::string& name, const std::vector<uint8_t>& b) {
  return write_file_atomic(dir + "/" + name, b).ok();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_container_corpus <output directory>\n");
    return 1;
  }
  const std::string dir = argv[1];
  const std::vector<std::pair<std::string, std::vector<uint8_t>>> valid = {
      {"valid_empty.mcs", stream(0, 0, false, "")},
      {"valid_one_frame.mcs", stream(1, 40, false, "")},
      {"valid_three_frames_metadata.mcs", stream(3, 200, false, R"({"name":"seed"})")},
      {"valid_zstd_payloads.mcs", stream(4, 600, true, R"({"zstd":true})")},
      {"valid_many_small_frames.mcs", stream(40, 8, false, "")},
  };
  bool ok = true;
  for (const auto& [name, bytes] : valid) {
    ok = ok && !bytes.empty() && save(dir, name, bytes);
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + std::ptrdiff_t(bytes.size() / 2));
    ok = ok && save(dir, "truncated_" + name, cut);
    std::vector<uint8_t> flipped = bytes;
    flipped[bytes.size() / 3] ^= 0x10;
    ok = ok && save(dir, "flipped_" + name, flipped);
  }
  return ok ? 0 : 1;
}
