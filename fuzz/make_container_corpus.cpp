// Writes the seed corpus of the container fuzz target (fuzz/corpus/container): valid .mcs 1.0
// streams of a few shapes, 1.1 and 1.2 streams with predicted frames (stand-in payloads: the
// container does not read them; real 1.2 payloads are in fuzz/corpus/decoder), streams with
// an extra chunk before the index (skippable: must open; must-understand: must be rejected),
// 1.1 streams whose index breaks a predicted-frame rule (must be rejected), plus truncated and
// bit-flipped copies, each under 4 KB.
//   make_container_corpus <output directory>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "format/bytes.h"
#include "format/container.h"
#include "format/crc32c.h"

namespace {

using namespace mc::fmt;

std::vector<uint8_t> payload(uint32_t seed, size_t n) {
  std::vector<uint8_t> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = uint8_t((seed * 131 + i * 17) ^ (i >> 3));
  return p;
}

// A stream of `frames` frames with `size`-byte payloads, a keyframe every `gop` frames and
// predicted frames between (gop 0 or 1: keyframes only); zstd-compressed payloads when
// `compressed`, metadata when `metadata` is non-empty.
std::vector<uint8_t> stream(uint32_t frames, size_t size, bool compressed,
                            const std::string& metadata, uint32_t gop = 0) {
  MemorySink sink;
  ContainerWriter w(&sink);
  SequenceHeader h;
  h.frame_rate_num = 24;
  h.encoder = "meshcache 0.1.0";
  h.settings = R"({"qp":11,"cl":7})";
  h.gop = gop;
  if (!w.begin(h).ok()) return {};
  for (uint32_t i = 0; i < frames; ++i) {
    std::vector<uint8_t> p = payload(i, size);
    if (compressed) p = zstd_compress(p, 3).value();
    const bool key = gop <= 1 || i % gop == 0;
    if (!w.add_frame(key ? FrameType::kKeyframe : FrameType::kPredicted, key ? i : i - 1, 8 * i,
                     12 * i, p)
             .ok())
      return {};
  }
  if (!metadata.empty() && !w.set_metadata(metadata).ok()) return {};
  if (!w.finish({-1, -1, -1}, {1, 1, 1}).ok()) return {};
  return sink.take();
}

// `bytes` with minor version `minor` and a chunk of `type` inserted before the frame index
// (the header CRC and the footer's index offset are fixed up).
std::vector<uint8_t> with_extra_chunk(std::vector<uint8_t> bytes, uint16_t minor, uint8_t type) {
  const size_t footer = bytes.size() - 16;
  const uint64_t index_offset = load_le64(&bytes[footer]);
  store_le16(&bytes[6], minor);
  store_le32(&bytes[12], crc32c(bytes.data(), 12));
  ByteWriter chunk;
  chunk.put_u8(type);
  chunk.put_varint(5);
  chunk.put_bytes(std::string_view("extra"));
  chunk.put_u32(crc32c(chunk.bytes().data(), chunk.size()));
  bytes.insert(bytes.begin() + std::ptrdiff_t(index_offset), chunk.bytes().begin(),
               chunk.bytes().end());
  const size_t new_footer = footer + chunk.size();
  store_le64(&bytes[new_footer], index_offset + chunk.size());
  store_le32(&bytes[new_footer + 12], crc32c(&bytes[new_footer], 12));
  return bytes;
}

// `bytes` with the header's minor version set to `minor` (and its CRC fixed up).
std::vector<uint8_t> with_minor(std::vector<uint8_t> bytes, uint16_t minor) {
  store_le16(&bytes[6], minor);
  store_le32(&bytes[12], crc32c(bytes.data(), 12));
  return bytes;
}

// `bytes` with frame index entry `entry` given frame type `type` and reference distance
// `distance` (both single-byte fields there, so the index keeps its size; its CRC is fixed
// up). Empty when the stream has no such entry.
std::vector<uint8_t> with_entry(std::vector<uint8_t> bytes, uint32_t entry, uint8_t type,
                                uint8_t distance) {
  const uint64_t index_offset = load_le64(&bytes[bytes.size() - 16]);
  const std::span<const uint8_t> rest(bytes.data() + index_offset, bytes.size() - index_offset);
  mc::fmt::ByteReader r(rest);
  if (!r.read_u8().ok()) return {};
  const auto body_size = r.read_varint();
  if (!body_size.ok()) return {};
  const size_t body = r.position();
  const auto count = r.read_varint32();
  if (!count.ok() || entry >= *count) return {};
  for (uint32_t i = 0;; ++i) {
    const size_t at = r.position();
    if (!r.read_u8().ok()) return {};
    const auto old_distance = r.read_varint32();
    if (!old_distance.ok()) return {};
    if (i == entry) {
      if (r.position() != at + 2 || distance >= 0x80) return {};
      bytes[index_offset + at] = type;
      bytes[index_offset + at + 1] = distance;
      break;
    }
    for (int field = 0; field < 4; ++field)
      if (!r.read_varint().ok()) return {};
  }
  const size_t crc_at = index_offset + body + size_t(*body_size);
  store_le32(&bytes[crc_at], crc32c(&bytes[index_offset], crc_at - index_offset));
  return bytes;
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
      {"valid_v1_1_skippable_chunk.mcs",
       with_extra_chunk(stream(2, 30, false, R"({"v":"1.1"})"), 1, 0x80)},
      {"unsupported_must_understand_chunk.mcs",
       with_extra_chunk(stream(2, 30, false, ""), 1, 0x42)},
      {"valid_v1_1_predicted_frames.mcs", stream(7, 24, false, R"({"gop":3})", 3)},
      {"valid_v1_1_predicted_zstd.mcs", stream(5, 300, true, "", 4)},
      {"valid_v1_2_predicted_frames.mcs", with_minor(stream(7, 24, false, "", 3), 2)},
      {"valid_v1_3_predicted_frames.mcs", with_minor(stream(7, 24, false, "", 3), 3)},
      {"unsupported_predicted_in_v1_0.mcs", with_minor(stream(3, 20, false, "", 3), 0)},
      {"corrupt_predicted_distance_2.mcs", with_entry(stream(3, 20, false, "", 3), 2, 1, 2)},
      {"corrupt_predicted_distance_0.mcs", with_entry(stream(3, 20, false, "", 3), 1, 1, 0)},
      {"corrupt_predicted_first_frame.mcs", with_entry(stream(3, 20, false, "", 3), 0, 1, 1)},
      {"corrupt_keyframe_entry_predicted_chunk.mcs",
       with_entry(stream(3, 20, false, "", 3), 1, 0, 0)},
      {"corrupt_predicted_entry_keyframe_chunk.mcs",
       with_entry(stream(4, 20, false, "", 3), 3, 1, 1)},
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
