// libFuzzer target over the whole decoding path: container + keyframe (Draco) decoding
// (codec/decoder.h). Each input is opened as a .mcs stream twice — with CRC checks, and with
// them off so that mutations reach the payload parsers behind the checksums — and every frame
// is decoded with small limits. Any crash, sanitizer report or allocation above the fuzzer's
// malloc limit is a bug. See fuzz/README.md.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "codec/decoder.h"

namespace {

void decode_all(const uint8_t* data, size_t size, bool verify_checksums) {
  mc::DecoderOptions options;
  options.limits.max_frames = 256;
  options.limits.max_frame_bytes = 1 << 20;
  options.limits.max_elements = 1 << 16;
  options.limits.verify_checksums = verify_checksums;
  auto decoder = mc::Decoder::open(
      std::make_unique<mc::fmt::MemorySource>(std::vector<uint8_t>(data, data + size)), options);
  if (!decoder.ok()) return;
  for (uint32_t i = 0; i < decoder->frame_count(); ++i) {
    auto mesh = decoder->decode_frame(i);
    if (!mesh.ok()) continue;
    for (const mc::Triangle& t : mesh->triangles)
      for (uint32_t v : t)
        if (v >= mesh->vertex_count()) __builtin_trap();  // the decoder promised valid indices
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  decode_all(data, size, true);
  decode_all(data, size, false);
  return 0;
}
