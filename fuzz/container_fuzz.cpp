// libFuzzer target for the .mcs container (format/container.h): opens a stream from the
// input bytes, reads every frame, the metadata and the random-access table, and
// zstd-decompresses each payload with a bounded output. A stream that opens is written again
// with ContainerWriter and must reopen with the same header, frames and metadata. Each input
// is read twice: with CRC checks, and without them, so mutations reach the parsing behind the
// checksums.
// Built with -fsanitize=fuzzer,address,undefined (fuzz/CMakeLists.txt, MC_BUILD_FUZZERS) and
// replayed over fuzz/corpus/container by container_fuzz_replay under ctest.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

#include "format/container.h"

namespace {

using namespace mc::fmt;

// Small limits keep each input fast; the reader must honour them whatever the bytes say.
Limits fuzz_limits(bool verify_checksums = true) {
  Limits l;
  l.verify_checksums = verify_checksums;
  l.max_frames = 1 << 12;
  l.max_frame_bytes = 1 << 20;
  l.max_metadata_bytes = 1 << 16;
  l.max_elements = 1 << 20;
  return l;
}

void check(bool condition) {
  if (!condition) std::abort();
}

// Writes what `r` read into a fresh stream and checks it reads back the same.
void check_rewrite(ContainerReader& r, const std::vector<std::vector<uint8_t>>& payloads) {
  MemorySink sink;
  ContainerWriter w(&sink, fuzz_limits());
  check(w.begin(r.header()).ok());
  for (size_t i = 0; i < payloads.size(); ++i) {
    const FrameInfo& f = r.frames()[i];
    check(w.add_frame(f.type, f.reference, f.vertex_count, f.triangle_count, payloads[i]).ok());
  }
  if (r.metadata()) check(w.set_metadata(*r.metadata()).ok());
  check(w.finish(r.header().bbox_min, r.header().bbox_max).ok());
  auto again = ContainerReader::open(std::make_unique<MemorySource>(sink.take()), fuzz_limits());
  check(again.ok());
  check(again->header() == r.header());
  check(again->metadata() == r.metadata());
  check(again->frames().size() == payloads.size());
  for (uint32_t i = 0; i < payloads.size(); ++i) {
    auto p = again->read_frame(i);
    check(p.ok() && *p == payloads[i]);
  }
}

void read_everything(const uint8_t* data, size_t size, bool verify_checksums) {
  auto source = MemorySource::view(std::span<const uint8_t>(data, size));
  auto reader = ContainerReader::open(std::make_unique<MemorySource>(std::move(source)),
                                      fuzz_limits(verify_checksums));
  if (!reader.ok()) return;
  ContainerReader& r = *reader;
  check(r.frames().size() == r.header().frame_count);
  std::vector<std::vector<uint8_t>> payloads;
  for (uint32_t i = 0; i < r.frames().size(); ++i) {
    check(r.keyframe_at_or_before(i) <= i);
    auto payload = r.read_frame(i);
    if (!payload.ok()) return;
    (void)zstd_decompress(*payload, 1 << 20);
    payloads.push_back(std::move(*payload));
  }
  check(!r.read_frame(uint32_t(r.frames().size())).ok());
  check_rewrite(r, payloads);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  read_everything(data, size, true);
  read_everything(data, size, false);
  return 0;
}
