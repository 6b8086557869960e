// Tests of format/container.h: the .mcs 1.0 / 1.1 writer and reader (spec/FORMAT.md). Round
// trips in memory and through files, metadata, random access, limits, golden streams (1.0 and
// 1.1), and hostile input: every truncated prefix, every flipped bit or byte, and hand-built
// streams with unknown chunks, newer versions, reserved bits and malformed predicted frames.
#include "format/container.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <new>
#include <unistd.h>

#include "format/bytes.h"
#include "format/crc32c.h"

// The largest single allocation since the last reset, to check that the reader never
// allocates what a size field claims before checking it against the bytes present.
static std::atomic<size_t> g_largest_allocation{0};

void* operator new(size_t n) {
  size_t seen = g_largest_allocation.load();
  while (n > seen && !g_largest_allocation.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// GCC sees free() paired with operator new once both are inlined; here they are the pair.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

namespace mc::fmt {
namespace {

// ---- Helpers ------------------------------------------------------------------------------

std::vector<uint8_t> payload_for(uint32_t frame, size_t size) {
  std::vector<uint8_t> p(size);
  uint32_t x = 0x9E3779B9u * (frame + 1);
  for (uint8_t& b : p) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = uint8_t(x);
  }
  return p;
}

SequenceHeader test_header() {
  SequenceHeader h;
  h.frame_rate_num = 30000;
  h.frame_rate_den = 1001;
  h.quantization_bits = 14;
  h.compression_level = 10;
  h.gop = 0;
  h.encoder = "meshcache 0.1.0";
  h.settings = R"({"qp":14,"cl":10})";
  return h;
}

constexpr std::array<float, 3> kMin = {-1.0f, -2.0f, -0.5f};
constexpr std::array<float, 3> kMax = {1.0f, 2.5f, 3.0f};

struct StreamSpec {
  uint32_t frames = 3;
  size_t payload_size = 100;
  std::optional<std::string> metadata = std::string(R"({"source":"test"})");
};

std::vector<uint8_t> write_stream(const StreamSpec& spec) {
  MemorySink sink;
  ContainerWriter w(&sink);
  EXPECT_TRUE(w.begin(test_header()).ok());
  for (uint32_t i = 0; i < spec.frames; ++i) {
    const auto p = payload_for(i, spec.payload_size + i);
    EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, i, 10 + i, 20 + i, p).ok());
  }
  if (spec.metadata) {
    EXPECT_TRUE(w.set_metadata(*spec.metadata).ok());
  }
  EXPECT_TRUE(w.finish(kMin, kMax).ok());
  return sink.take();
}

StatusOr<ContainerReader> open_bytes(std::vector<uint8_t> bytes, const Limits& limits = {}) {
  return ContainerReader::open(std::make_unique<MemorySource>(std::move(bytes)), limits);
}

// Opens `bytes` and reads every frame; returns the first error (or ok).
Status open_and_read_all(std::vector<uint8_t> bytes) {
  MC_ASSIGN_OR_RETURN(ContainerReader r, open_bytes(std::move(bytes)));
  for (uint32_t i = 0; i < r.frames().size(); ++i) MC_RETURN_IF_ERROR(r.read_frame(i).status());
  return Status();
}

bool is_stream_error(StatusCode c) {
  return c == StatusCode::kCorruptStream || c == StatusCode::kUnsupportedVersion ||
         c == StatusCode::kLimitExceeded;
}

// Hand-built streams, written from the spec independently of ContainerWriter.
struct RawStream {
  std::vector<uint8_t> bytes;

  static std::vector<uint8_t> chunk(uint8_t type, std::span<const uint8_t> body) {
    ByteWriter w;
    w.put_u8(type);
    w.put_varint(body.size());
    w.put_bytes(body);
    w.put_u32(crc32c(w.bytes().data(), w.size()));
    return w.take();
  }
  void header(uint16_t major = 1, uint16_t minor = 0, uint32_t flags = 0) {
    ByteWriter w;
    w.put_bytes(std::vector<uint8_t>{0x89, 'M', 'C', 'S'});
    w.put_u16(major);
    w.put_u16(minor);
    w.put_u32(flags);
    w.put_u32(crc32c(w.bytes().data(), w.size()));
    append(w.bytes());
  }
  // A sequence header for `frames` frames; `extra` bytes follow the 1.0 fields.
  void sequence_header(uint32_t frames, std::vector<uint8_t> extra = {}) {
    ByteWriter w;
    w.put_u32(frames);
    w.put_u32(24);
    w.put_u32(1);
    for (int i = 0; i < 3; ++i) w.put_f32(0.0f);
    for (int i = 0; i < 3; ++i) w.put_f32(1.0f);
    w.put_u8(11);
    w.put_u8(7);
    w.put_u32(0);
    w.put_varint(3);
    w.put_bytes(std::string_view("raw"));
    w.put_varint(2);
    w.put_bytes(std::string_view("{}"));
    w.put_bytes(extra);
    append(chunk(0x01, w.bytes()));
  }
  // A frame chunk of `chunk_type` (0x02 keyframe, 0x03 predicted) with `index` + 3 vertices
  // and `index` + 1 triangles; returns its offset.
  uint64_t frame(uint8_t chunk_type, uint32_t index, std::vector<uint8_t> payload,
                 uint32_t stored_index, uint32_t distance) {
    const uint64_t at = bytes.size();
    ByteWriter w;
    w.put_varint(stored_index);
    w.put_varint(distance);
    w.put_varint(3 + index);
    w.put_varint(1 + index);
    w.put_bytes(payload);
    append(chunk(chunk_type, w.bytes()));
    return at;
  }
  uint64_t keyframe(uint32_t index, std::vector<uint8_t> payload, uint32_t stored_index) {
    return frame(0x02, index, std::move(payload), stored_index, 0);
  }
  void append(std::span<const uint8_t> b) { bytes.insert(bytes.end(), b.begin(), b.end()); }
  void other_chunk(uint8_t type, std::string_view body) {
    append(chunk(type, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(body.data()),
                                                body.size())));
  }
  struct Entry {
    uint8_t type;
    uint32_t frame;
    uint64_t gap, size;
    uint32_t distance = 0;  // reference distance
  };
  void index_and_footer(const std::vector<Entry>& entries, std::vector<uint8_t> extra = {}) {
    ByteWriter w;
    w.put_varint(entries.size());
    for (const Entry& e : entries) {
      w.put_u8(e.type);
      w.put_varint(e.distance);
      w.put_varint(3 + e.frame);
      w.put_varint(1 + e.frame);
      w.put_varint(e.gap);
      w.put_varint(e.size);
    }
    w.put_bytes(extra);
    const uint64_t index_offset = bytes.size();
    append(chunk(0x05, w.bytes()));
    ByteWriter f;
    f.put_u64(index_offset);
    f.put_bytes(std::vector<uint8_t>{'S', 'C', 'M', 0x89});
    f.put_u32(crc32c(f.bytes().data(), f.size()));
    append(f.bytes());
  }
};

// Two keyframes with optional chunks before, between and after them.
struct RawSpec {
  uint16_t major = 1, minor = 0;
  uint32_t flags = 0;
  std::vector<uint8_t> header_extra, index_extra;
  std::optional<uint8_t> between, after;  // type of an extra chunk there
  uint8_t second_type = 0;                // index entry type of frame 1
  uint32_t second_stored_index = 1;
};

std::vector<uint8_t> build_raw(const RawSpec& s) {
  RawStream r;
  r.header(s.major, s.minor, s.flags);
  r.sequence_header(2, s.header_extra);
  const uint64_t f0 = r.keyframe(0, {1, 2, 3}, 0);
  const uint64_t end0 = r.bytes.size();
  if (s.between) r.other_chunk(*s.between, "between");
  const uint64_t f1 = r.keyframe(1, {4, 5}, s.second_stored_index);
  const uint64_t end1 = r.bytes.size();
  if (s.after) r.other_chunk(*s.after, "after");
  r.index_and_footer({{0, 0, 0, end0 - f0}, {s.second_type, 1, f1 - end0, end1 - f1}},
                     s.index_extra);
  return r.bytes;
}

// ---- Round trips --------------------------------------------------------------------------

TEST(Container, MemoryRoundTrip) {
  const StreamSpec spec;
  auto r = open_bytes(write_stream(spec));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  SequenceHeader expected = test_header();
  expected.frame_count = spec.frames;
  expected.bbox_min = kMin;
  expected.bbox_max = kMax;
  EXPECT_EQ(r->header(), expected);
  EXPECT_EQ(r->format_minor(), 0);  // keyframes only: written as 1.0
  ASSERT_EQ(r->frames().size(), spec.frames);
  for (uint32_t i = 0; i < spec.frames; ++i) {
    const FrameInfo& f = r->frames()[i];
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.type, FrameType::kKeyframe);
    EXPECT_EQ(f.reference, i);
    EXPECT_EQ(f.vertex_count, 10 + i);
    EXPECT_EQ(f.triangle_count, 20 + i);
    auto payload = r->read_frame(i);
    ASSERT_TRUE(payload.ok()) << payload.status().to_string();
    EXPECT_EQ(*payload, payload_for(i, spec.payload_size + i));
  }
  ASSERT_TRUE(r->metadata().has_value());
  EXPECT_EQ(*r->metadata(), *spec.metadata);
  EXPECT_EQ(r->read_frame(spec.frames).status().code(), StatusCode::kInvalidArgument);
}

TEST(Container, WriterAndReaderAgreeOnFrameIndex) {
  MemorySink sink;
  ContainerWriter w(&sink);
  ASSERT_TRUE(w.begin(test_header()).ok());
  for (uint32_t i = 0; i < 4; ++i)
    ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, i, 1, 1, payload_for(i, 7 * i)).ok());
  ASSERT_TRUE(w.finish(kMin, kMax).ok());
  const std::vector<FrameInfo> written = w.frames();
  auto r = open_bytes(sink.take());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->frames(), written);
}

TEST(Container, FileRoundTrip) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mc_container_" + std::to_string(::getpid()) + ".mcs"))
                               .string();
  {
    auto sink = AtomicFileSink::create(path);
    ASSERT_TRUE(sink.ok()) << sink.status().to_string();
    ContainerWriter w(&*sink);
    ASSERT_TRUE(w.begin(test_header()).ok());
    for (uint32_t i = 0; i < 5; ++i)
      ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, i, 100, 200, payload_for(i, 3000)).ok());
    ASSERT_TRUE(w.set_metadata(R"({"file":true})").ok());
    ASSERT_TRUE(w.finish(kMin, kMax).ok());
    ASSERT_TRUE(sink->commit().ok());
  }
  auto bytes = read_file(path);
  ASSERT_TRUE(bytes.ok());
  StreamSpec spec;
  EXPECT_EQ(*bytes, [] {  // the file holds exactly what a memory sink gets
    MemorySink sink;
    ContainerWriter w(&sink);
    EXPECT_TRUE(w.begin(test_header()).ok());
    for (uint32_t i = 0; i < 5; ++i)
      EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, i, 100, 200, payload_for(i, 3000)).ok());
    EXPECT_TRUE(w.set_metadata(R"({"file":true})").ok());
    EXPECT_TRUE(w.finish(kMin, kMax).ok());
    return sink.take();
  }());

  auto r = ContainerReader::open_file(path);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->header().frame_count, 5u);
  EXPECT_EQ(*r->metadata(), R"({"file":true})");
  for (uint32_t i : {4u, 0u, 2u}) {  // random access order
    auto p = r->read_frame(i);
    ASSERT_TRUE(p.ok()) << p.status().to_string();
    EXPECT_EQ(*p, payload_for(i, 3000));
  }
  std::filesystem::remove(path);
  EXPECT_EQ(ContainerReader::open_file(path).status().code(), StatusCode::kIoError);
}

TEST(Container, FileErrorsNameTheFile) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("mc_container_bad_" + std::to_string(::getpid()) + ".mcs"))
                               .string();
  std::vector<uint8_t> bytes = write_stream({});
  bytes.pop_back();
  ASSERT_TRUE(write_file_atomic(path, bytes).ok());
  auto r = ContainerReader::open_file(path);
  EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream);
  EXPECT_EQ(r.status().message().rfind(path, 0), 0u) << r.status().to_string();
  std::filesystem::remove(path);
}

TEST(Container, EmptySequenceAndNoMetadata) {
  StreamSpec spec;
  spec.frames = 0;
  spec.metadata.reset();
  auto r = open_bytes(write_stream(spec));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->header().frame_count, 0u);
  EXPECT_TRUE(r->frames().empty());
  EXPECT_FALSE(r->metadata().has_value());
  EXPECT_EQ(r->keyframe_at_or_before(5), 0u);
}

TEST(Container, EmptyPayloadAndEmptyMetadata) {
  MemorySink sink;
  ContainerWriter w(&sink);
  ASSERT_TRUE(w.begin(SequenceHeader{}).ok());
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 0, 0, {}).ok());
  ASSERT_TRUE(w.set_metadata("").ok());
  ASSERT_TRUE(w.finish({}, {}).ok());
  auto r = open_bytes(sink.take());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r->metadata(), "");
  auto p = r->read_frame(0);
  ASSERT_TRUE(p.ok()) << p.status().to_string();
  EXPECT_TRUE(p->empty());
}

TEST(Container, WritingTwiceGivesIdenticalBytes) {
  EXPECT_EQ(write_stream({}), write_stream({}));
}

TEST(Container, KeyframeAtOrBefore) {
  StreamSpec spec;
  spec.frames = 6;
  auto r = open_bytes(write_stream(spec));
  ASSERT_TRUE(r.ok());
  for (uint32_t i = 0; i < 6; ++i) EXPECT_EQ(r->keyframe_at_or_before(i), i);
  EXPECT_EQ(r->keyframe_at_or_before(100), 5u);  // clamped to the last frame
}

// 60 keyframes of ~6 KB: the container must add at most 1% to the Draco payloads.
TEST(Container, OverheadIsBelowOnePercent) {
  MemorySink sink;
  ContainerWriter w(&sink);
  ASSERT_TRUE(w.begin(test_header()).ok());
  uint64_t payload_bytes = 0;
  for (uint32_t i = 0; i < 60; ++i) {
    const auto p = payload_for(i, 6000 + 37 * i);
    payload_bytes += p.size();
    ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, i, 1500 + i, 3000 + 2 * i, p).ok());
  }
  ASSERT_TRUE(w.finish(kMin, kMax).ok());
  const uint64_t overhead = sink.size() - payload_bytes;
  EXPECT_LE(overhead * 100, payload_bytes) << overhead << " bytes over " << payload_bytes;
  EXPECT_LE(overhead, 60u * 24 + 200);  // about 24 bytes per frame plus fixed structures
}

// ---- Writer misuse ------------------------------------------------------------------------

TEST(ContainerWriter, RejectsBadCallsAndFields) {
  MemorySink sink;
  ContainerWriter w(&sink);
  EXPECT_FALSE(w.add_frame(FrameType::kKeyframe, 0, 1, 1, {}).ok());  // before begin
  SequenceHeader bad = test_header();
  bad.encoder = "\xFF";
  EXPECT_EQ(w.begin(bad).code(), StatusCode::kInvalidArgument);
  bad = test_header();
  bad.frame_rate_den = 0;
  EXPECT_EQ(w.begin(bad).code(), StatusCode::kInvalidArgument);
  bad = test_header();
  bad.quantization_bits = 31;
  EXPECT_EQ(w.begin(bad).code(), StatusCode::kInvalidArgument);
  bad = test_header();
  bad.settings.assign(kMaxSettingsBytes + 1, 'x');
  EXPECT_EQ(w.begin(bad).code(), StatusCode::kInvalidArgument);

  ASSERT_TRUE(w.begin(test_header()).ok());
  EXPECT_FALSE(w.begin(test_header()).ok());
  EXPECT_EQ(w.add_frame(FrameType::kPredicted, 0, 1, 1, {}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(w.add_frame(FrameType::kKeyframe, 3, 1, 1, {}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(w.set_metadata("\xC0\xAF").code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 1, 1, {}).ok());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(w.finish({nan, 0, 0}, kMax).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(w.finish(kMax, kMin).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(w.finish(kMin, kMax).ok());
  EXPECT_FALSE(w.add_frame(FrameType::kKeyframe, 1, 1, 1, {}).ok());
  EXPECT_FALSE(w.finish(kMin, kMax).ok());
}

TEST(ContainerWriter, RefusesToExceedItsLimits) {
  Limits limits;
  limits.max_frames = 2;
  limits.max_elements = 100;
  limits.max_frame_bytes = 64;
  limits.max_metadata_bytes = 4;
  MemorySink sink;
  ContainerWriter w(&sink, limits);
  ASSERT_TRUE(w.begin(test_header()).ok());
  EXPECT_EQ(w.add_frame(FrameType::kKeyframe, 0, 101, 1, {}).code(),
            StatusCode::kLimitExceeded);
  EXPECT_EQ(w.add_frame(FrameType::kKeyframe, 0, 1, 1, payload_for(0, 64)).code(),
            StatusCode::kLimitExceeded);
  EXPECT_EQ(w.set_metadata("12345").code(), StatusCode::kLimitExceeded);
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 1, 1, {}).ok());
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 1, 1, 1, {}).ok());
  EXPECT_EQ(w.add_frame(FrameType::kKeyframe, 2, 1, 1, {}).code(), StatusCode::kLimitExceeded);
}

// ---- Reader limits ------------------------------------------------------------------------

TEST(ContainerReader, EnforcesLimits) {
  StreamSpec spec;
  spec.frames = 4;
  spec.payload_size = 500;
  const std::vector<uint8_t> bytes = write_stream(spec);
  Limits l;
  l.max_frames = 3;
  EXPECT_EQ(open_bytes(bytes, l).status().code(), StatusCode::kLimitExceeded);
  l = Limits{};
  l.max_frame_bytes = 400;
  EXPECT_EQ(open_bytes(bytes, l).status().code(), StatusCode::kLimitExceeded);
  l = Limits{};
  l.max_elements = 12;  // frames have 10+i vertices
  EXPECT_EQ(open_bytes(bytes, l).status().code(), StatusCode::kLimitExceeded);
  l = Limits{};
  l.max_metadata_bytes = 3;
  auto r = open_bytes(bytes, l);
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  EXPECT_NE(r.status().message().find("metadata"), std::string::npos);
  l.max_metadata_bytes = spec.metadata->size();
  EXPECT_TRUE(open_bytes(bytes, l).ok());
}

// A frame count far beyond the bytes present is rejected before anything is allocated.
TEST(ContainerReader, HugeCountsDoNotAllocate) {
  RawStream r;
  r.header();
  r.sequence_header(1000000);
  r.index_and_footer({});
  auto opened = open_bytes(r.bytes);
  EXPECT_EQ(opened.status().code(), StatusCode::kCorruptStream);
  // An index that claims as many frames as the header but holds no entries.
  RawStream claims;
  claims.header();
  claims.sequence_header(1000000);
  ByteWriter body;
  body.put_varint(1000000);
  claims.append(RawStream::chunk(0x05, body.bytes()));
  ByteWriter footer;
  footer.put_u64(claims.bytes.size() - RawStream::chunk(0x05, body.bytes()).size());
  footer.put_bytes(std::vector<uint8_t>{'S', 'C', 'M', 0x89});
  footer.put_u32(crc32c(footer.bytes().data(), footer.size()));
  claims.append(footer.bytes());
  g_largest_allocation = 0;
  auto short_index = open_bytes(claims.bytes);
  EXPECT_LT(g_largest_allocation.load(), size_t(64) << 10);
  EXPECT_EQ(short_index.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(short_index.status().message().find("too short"), std::string::npos)
      << short_index.status().to_string();
  RawStream big;
  big.header();
  big.sequence_header(UINT32_MAX);
  big.index_and_footer({});
  EXPECT_EQ(open_bytes(big.bytes).status().code(), StatusCode::kLimitExceeded);
}

// ---- Golden stream ------------------------------------------------------------------------

// Format 1.0 bytes that must decode forever: two keyframes, metadata.
const std::vector<uint8_t> kGolden = {
#include "golden_v1_0.inc"
};

std::vector<uint8_t> write_golden() {
  MemorySink sink;
  ContainerWriter w(&sink);
  SequenceHeader h;
  h.frame_rate_num = 25;
  h.frame_rate_den = 1;
  h.quantization_bits = 11;
  h.compression_level = 7;
  h.encoder = "meshcache 0.1.0";
  h.settings = R"({"qp":11})";
  EXPECT_TRUE(w.begin(h).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 4, 2, std::vector<uint8_t>{'D', 'R', 'A'}).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, 1, 300, 500, std::vector<uint8_t>{1, 2}).ok());
  EXPECT_TRUE(w.set_metadata(R"({"name":"golden"})").ok());
  EXPECT_TRUE(w.finish({-1.0f, 0.0f, 0.5f}, {1.0f, 2.0f, 4.5f}).ok());
  return sink.take();
}

TEST(ContainerGolden, DecodesAndIsReproducedByTheWriter) {
  auto r = open_bytes(kGolden);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->header().frame_count, 2u);
  EXPECT_EQ(r->header().frame_rate_num, 25u);
  EXPECT_EQ(r->header().encoder, "meshcache 0.1.0");
  EXPECT_EQ(r->header().settings, R"({"qp":11})");
  EXPECT_EQ(r->header().bbox_max, (std::array<float, 3>{1.0f, 2.0f, 4.5f}));
  EXPECT_EQ(*r->metadata(), R"({"name":"golden"})");
  ASSERT_EQ(r->frames().size(), 2u);
  EXPECT_EQ(r->frames()[1].vertex_count, 300u);
  EXPECT_EQ(r->frames()[1].triangle_count, 500u);
  EXPECT_EQ(*r->read_frame(0), (std::vector<uint8_t>{'D', 'R', 'A'}));
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{1, 2}));
  EXPECT_EQ(write_golden(), kGolden);
}

// ---- Hostile input ------------------------------------------------------------------------

// Every proper prefix, each in a heap block of exactly its size so ASan sees over-reads.
TEST(ContainerHostile, EveryTruncatedPrefixFailsCleanly) {
  StreamSpec spec;
  spec.frames = 3;
  spec.payload_size = 40;
  const std::vector<uint8_t> full = write_stream(spec);
  for (size_t n = 0; n < full.size(); ++n) {
    std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
    std::copy(full.begin(), full.begin() + std::ptrdiff_t(n), block.get());
    auto source = std::make_unique<MemorySource>(
        MemorySource::view(std::span<const uint8_t>(block.get(), n)));
    auto r = ContainerReader::open(std::move(source));
    ASSERT_FALSE(r.ok()) << "prefix of " << n << " bytes opened";
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << r.status().to_string();
  }
}

// Every single-bit flip of a small stream is detected, and the reported code is a stream
// error; a flip inside a frame payload is reported as that frame's CRC mismatch.
TEST(ContainerHostile, EveryBitFlipIsDetected) {
  const std::vector<uint8_t> good = write_golden();
  auto r = open_bytes(good);
  ASSERT_TRUE(r.ok());
  const FrameInfo f1 = r->frames()[1];
  const uint64_t payload1_begin = f1.offset + f1.size - 4 - 2;  // two payload bytes, then CRC
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = good;
      bad[byte] ^= uint8_t(1u << bit);
      const Status s = open_and_read_all(bad);
      ASSERT_FALSE(s.ok()) << "flip of byte " << byte << " bit " << bit << " went unnoticed";
      EXPECT_TRUE(is_stream_error(s.code())) << s.to_string();
      if (byte >= payload1_begin && byte < payload1_begin + 2) {
        EXPECT_NE(s.message().find("CRC mismatch"), std::string::npos) << s.to_string();
      }
    }
  }
}

TEST(ContainerReader, ChecksumsCanBeSkippedButStructureIsStillChecked) {
  std::vector<uint8_t> bytes = write_golden();
  auto r = open_bytes(bytes);
  ASSERT_TRUE(r.ok());
  const FrameInfo f0 = r->frames()[0];
  bytes[f0.offset + f0.size - 5] ^= 1;  // last payload byte of frame 0
  Limits no_crc;
  no_crc.verify_checksums = false;
  auto lax = open_bytes(bytes, no_crc);
  ASSERT_TRUE(lax.ok()) << lax.status().to_string();
  EXPECT_EQ(*lax->read_frame(0), (std::vector<uint8_t>{'D', 'R', '@'}));
  auto strict = open_bytes(bytes);
  ASSERT_TRUE(strict.ok());
  EXPECT_EQ(strict->read_frame(0).status().code(), StatusCode::kCorruptStream);
  bytes[3] ^= 1;  // magic
  EXPECT_EQ(open_bytes(bytes, no_crc).status().code(), StatusCode::kCorruptStream);
}

TEST(ContainerHostile, EveryByteInvertedFailsCleanly) {
  StreamSpec spec;
  spec.frames = 4;
  spec.payload_size = 200;
  const std::vector<uint8_t> good = write_stream(spec);
  for (size_t byte = 0; byte < good.size(); ++byte) {
    std::vector<uint8_t> bad = good;
    bad[byte] ^= 0xFF;
    const Status s = open_and_read_all(bad);
    ASSERT_FALSE(s.ok()) << "byte " << byte;
    EXPECT_TRUE(is_stream_error(s.code())) << s.to_string();
  }
}

TEST(ContainerHostile, HandBuiltStreamMatchesTheSpec) {
  const std::vector<uint8_t> bytes = build_raw({});
  auto r = open_bytes(bytes);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->header().encoder, "raw");
  EXPECT_EQ(*r->read_frame(0), (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{4, 5}));
  EXPECT_EQ(r->frames()[1].vertex_count, 4u);
}

TEST(ContainerHostile, UnknownSkippableChunksAreSkipped) {
  RawSpec s;
  s.between = 0x80;
  s.after = 0xFF;
  auto r = open_bytes(build_raw(s));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{4, 5}));
  EXPECT_FALSE(r->metadata().has_value());
}

TEST(ContainerHostile, MetadataBetweenFramesIsFound) {
  RawSpec s;
  s.between = 0x04;
  auto r = open_bytes(build_raw(s));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r->metadata(), "between");
}

TEST(ContainerHostile, UnknownMustUnderstandChunkIsRejected) {
  for (uint8_t type : std::vector<uint8_t>{0x00, 0x06, 0x42, 0x7F}) {
    RawSpec s;
    s.after = type;
    auto r = open_bytes(build_raw(s));
    EXPECT_EQ(r.status().code(), StatusCode::kUnsupportedVersion) << int(type);
    EXPECT_NE(r.status().message().find("must-understand"), std::string::npos);
  }
}

TEST(ContainerHostile, ChunksThatMustBeIndexedAreRejectedBetweenFrames) {
  for (uint8_t type : std::vector<uint8_t>{0x01, 0x02, 0x03, 0x05}) {
    RawSpec s;
    s.between = type;
    EXPECT_EQ(open_bytes(build_raw(s)).status().code(), StatusCode::kCorruptStream) << int(type);
  }
  RawSpec two_metadata;
  two_metadata.between = 0x04;
  two_metadata.after = 0x04;
  EXPECT_EQ(open_bytes(build_raw(two_metadata)).status().code(), StatusCode::kCorruptStream);
}

TEST(ContainerHostile, NewerMajorIsRejectedNewerMinorIsRead) {
  RawSpec major;
  major.major = 2;
  EXPECT_EQ(open_bytes(build_raw(major)).status().code(), StatusCode::kUnsupportedVersion);
  RawSpec zero;
  zero.major = 0;
  EXPECT_EQ(open_bytes(build_raw(zero)).status().code(), StatusCode::kUnsupportedVersion);

  RawSpec minor;  // a newer minor with a new skippable chunk and new trailing fields
  minor.minor = uint16_t(kFormatMinor + 1);
  minor.between = 0x9A;
  minor.header_extra = {7, 7, 7};
  minor.index_extra = {1, 2};
  auto r = open_bytes(build_raw(minor));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->format_minor(), kFormatMinor + 1);
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{4, 5}));

  RawSpec trailing;  // the same trailing fields in a 1.0 stream are corrupt
  trailing.header_extra = {7};
  EXPECT_EQ(open_bytes(build_raw(trailing)).status().code(), StatusCode::kCorruptStream);
  trailing = RawSpec{};
  trailing.index_extra = {1};
  EXPECT_EQ(open_bytes(build_raw(trailing)).status().code(), StatusCode::kCorruptStream);
}

TEST(ContainerHostile, ReservedBitsAreRejected) {
  for (uint32_t flags : {1u, 0x80000000u}) {
    RawSpec s;
    s.flags = flags;
    auto r = open_bytes(build_raw(s));
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream);
    EXPECT_NE(r.status().message().find("reserved"), std::string::npos);
  }
  RawSpec type;
  type.second_type = 2;  // reserved frame type
  EXPECT_EQ(open_bytes(build_raw(type)).status().code(), StatusCode::kCorruptStream);
}

TEST(ContainerHostile, PredictedFramesAreUnsupportedIn1_0) {
  RawSpec s;
  s.second_type = 1;
  EXPECT_EQ(open_bytes(build_raw(s)).status().code(), StatusCode::kUnsupportedVersion);
}

TEST(ContainerHostile, ChunkDisagreeingWithItsIndexEntryIsCorrupt) {
  RawSpec s;
  s.second_stored_index = 7;  // chunk says frame 7, index says frame 1
  auto r = open_bytes(build_raw(s));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_TRUE(r->read_frame(0).ok());
  auto bad = r->read_frame(1);
  EXPECT_EQ(bad.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(bad.status().message().find("frame 1"), std::string::npos);
}

TEST(ContainerHostile, IndexPointingOutsideOrOverlappingIsCorrupt) {
  // Frame chunk sizes in the index that overlap the next chunk or run into the index.
  RawStream r;
  r.header();
  r.sequence_header(2);
  const uint64_t f0 = r.keyframe(0, {1, 2, 3}, 0);
  const uint64_t f1 = r.keyframe(1, {4}, 1);
  const uint64_t end = r.bytes.size();
  RawStream overlap = r, past = r, not_frame = r;
  overlap.index_and_footer({{0, 0, 0, f1 - f0 + 1}, {0, 1, 0, end - f1}});
  EXPECT_EQ(open_bytes(overlap.bytes).status().code(), StatusCode::kCorruptStream);
  past.index_and_footer({{0, 0, 0, f1 - f0}, {0, 1, 0, end - f1 + 100}});
  EXPECT_EQ(open_bytes(past.bytes).status().code(), StatusCode::kCorruptStream);
  not_frame.index_and_footer({{0, 0, 0, f1 - f0}, {0, 1, UINT64_MAX, 10}});
  EXPECT_EQ(open_bytes(not_frame.bytes).status().code(), StatusCode::kCorruptStream);
}

// ---- Format 1.1: predicted frames ---------------------------------------------------------

// Frame i is a keyframe when `keyframe[i]`, else predicted from frame i - 1; payloads as
// payload_for(i, 30 + i), `10 + i` vertices, `20 + i` triangles.
std::vector<uint8_t> write_predicted_stream(const std::vector<bool>& keyframe,
                                            std::vector<FrameInfo>* written = nullptr) {
  MemorySink sink;
  ContainerWriter w(&sink);
  EXPECT_TRUE(w.begin(test_header()).ok());
  for (uint32_t i = 0; i < keyframe.size(); ++i) {
    const FrameType type = keyframe[i] ? FrameType::kKeyframe : FrameType::kPredicted;
    const Status s = w.add_frame(type, keyframe[i] ? i : i - 1, 10 + i, 20 + i,
                                 payload_for(i, 30 + i));
    EXPECT_TRUE(s.ok()) << s.to_string();
  }
  EXPECT_TRUE(w.set_metadata(R"({"gop":3})").ok());
  EXPECT_TRUE(w.finish(kMin, kMax).ok());
  if (written) *written = w.frames();
  return sink.take();
}

const std::vector<bool> kKPPKPPP = {true, false, false, true, false, false, false};

TEST(ContainerV1_1, RoundTripWithPredictedFrames) {
  std::vector<FrameInfo> written;
  auto r = open_bytes(write_predicted_stream(kKPPKPPP, &written));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->format_minor(), 1);
  EXPECT_EQ(r->frames(), written);
  ASSERT_EQ(r->frames().size(), kKPPKPPP.size());
  const uint32_t expected_keyframe[] = {0, 0, 0, 3, 3, 3, 3};
  for (uint32_t i = 0; i < kKPPKPPP.size(); ++i) {
    const FrameInfo& f = r->frames()[i];
    EXPECT_EQ(f.type, kKPPKPPP[i] ? FrameType::kKeyframe : FrameType::kPredicted) << i;
    EXPECT_EQ(f.reference, kKPPKPPP[i] ? i : i - 1) << i;
    EXPECT_EQ(f.vertex_count, 10 + i);
    EXPECT_EQ(f.triangle_count, 20 + i);
    EXPECT_EQ(r->keyframe_at_or_before(i), expected_keyframe[i]) << i;
    auto payload = r->read_frame(i);
    ASSERT_TRUE(payload.ok()) << payload.status().to_string();
    EXPECT_EQ(*payload, payload_for(i, 30 + i));
  }
  EXPECT_EQ(r->keyframe_at_or_before(100), 3u);
  EXPECT_EQ(*r->metadata(), R"({"gop":3})");
  EXPECT_EQ(write_predicted_stream(kKPPKPPP), write_predicted_stream(kKPPKPPP));
}

// The minor version is 1 exactly when a predicted frame was written; the header CRC follows.
TEST(ContainerV1_1, MinorIsOneOnlyWithPredictedFrames) {
  const std::vector<std::pair<std::vector<bool>, uint16_t>> cases = {
      {{}, 0}, {{true}, 0}, {{true, true, true}, 0}, {{true, false}, 1}, {{true, true, false}, 1}};
  for (const auto& [keyframe, minor] : cases) {
    const std::vector<uint8_t> bytes = write_predicted_stream(keyframe);
    EXPECT_EQ(load_le16(&bytes[6]), minor) << keyframe.size() << " frames";
    EXPECT_EQ(load_le32(&bytes[12]), crc32c(bytes.data(), 12));
    auto r = open_bytes(bytes);
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(r->format_minor(), minor);
  }
}

// ---- Format 1.2: the minor version a payload needs ------------------------------------------

// The writer stamps the newest minor any frame needs: the frame type's (1 for predicted
// frames) or what add_frame() was told the payload needs (the codec's range-coded predicted
// frames need 1.2, those welded by position 1.3).
TEST(ContainerV1_2, MinorIsTheNewestAFrameNeeds) {
  struct Case {
    std::vector<std::pair<bool, uint16_t>> frames;  // keyframe?, payload minor
    uint16_t minor;
  };
  const std::vector<Case> cases = {{{{true, 0}, {false, 2}, {false, 1}}, 2},
                                   {{{true, 0}, {false, 1}, {true, 0}, {false, 2}}, 2},
                                   {{{true, 0}, {false, 0}}, 1},
                                   {{{true, 0}, {false, 1}}, 1},
                                   {{{true, 0}, {true, 0}}, 0},
                                   {{{true, 2}}, 2},
                                   {{{true, 0}, {false, 2}, {false, 3}, {false, 2}}, 3},
                                   {{{true, 0}, {false, 3}, {true, 0}, {false, 1}}, 3}};
  for (const Case& c : cases) {
    MemorySink sink;
    ContainerWriter w(&sink);
    ASSERT_TRUE(w.begin(test_header()).ok());
    for (uint32_t i = 0; i < c.frames.size(); ++i) {
      const auto [key, payload_minor] = c.frames[i];
      const Status s = w.add_frame(key ? FrameType::kKeyframe : FrameType::kPredicted,
                                   key ? i : i - 1, 1, 1, payload_for(i, 5), payload_minor);
      ASSERT_TRUE(s.ok()) << s.to_string();
    }
    ASSERT_TRUE(w.finish(kMin, kMax).ok());
    const std::vector<uint8_t> bytes = sink.take();
    EXPECT_EQ(load_le16(&bytes[6]), c.minor);
    EXPECT_EQ(load_le32(&bytes[12]), crc32c(bytes.data(), 12));
    auto r = open_bytes(bytes);
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_EQ(r->format_minor(), c.minor);
  }
}

TEST(ContainerWriterV1_2, RefusesAPayloadOfANewerMinor) {
  MemorySink sink;
  ContainerWriter w(&sink);
  ASSERT_TRUE(w.begin(test_header()).ok());
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 1, 1, {}).ok());
  const Status s = w.add_frame(FrameType::kPredicted, 0, 1, 1, {}, uint16_t(kFormatMinor + 1));
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << s.to_string();
  ASSERT_TRUE(w.add_frame(FrameType::kPredicted, 0, 1, 1, {}, kFormatMinor).ok());
  ASSERT_TRUE(w.finish(kMin, kMax).ok());
  EXPECT_EQ(w.frames().size(), 2u);
}

TEST(ContainerWriterV1_1, RefusesMisplacedPredictedFrames) {
  MemorySink sink;
  ContainerWriter w(&sink);
  ASSERT_TRUE(w.begin(test_header()).ok());
  const Status first = w.add_frame(FrameType::kPredicted, 0, 1, 1, {});
  EXPECT_EQ(first.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(first.message().find("first frame"), std::string::npos) << first.to_string();
  ASSERT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 1, 1, {}).ok());
  ASSERT_TRUE(w.add_frame(FrameType::kPredicted, 0, 1, 1, {}).ok());
  for (uint32_t reference : {2u, 0u, 3u, UINT32_MAX}) {  // frame 2 must reference frame 1
    const Status s = w.add_frame(FrameType::kPredicted, reference, 1, 1, {});
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << reference;
  }
  EXPECT_EQ(w.add_frame(FrameType::kKeyframe, 1, 1, 1, {}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(w.add_frame(FrameType(2), 2, 1, 1, {}).code(), StatusCode::kInvalidArgument);
  ASSERT_TRUE(w.add_frame(FrameType::kPredicted, 1, 1, 1, {}).ok());  // refusals wrote nothing
  ASSERT_TRUE(w.finish(kMin, kMax).ok());
  auto r = open_bytes(sink.take());
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  ASSERT_EQ(r->frames().size(), 3u);
  EXPECT_EQ(r->frames()[2].reference, 1u);
}

// Hand-built: keyframe 0, then frame 1 with index entry type `entry_type`, reference distance
// `distance` (in the chunk and the entry) and chunk type `chunk_type`, in a 1.`minor` stream.
struct RawPredicted {
  uint16_t minor = 1;
  uint8_t entry_type = 1, chunk_type = 0x03;
  uint32_t distance = 1;
  bool predicted_first = false;  // frame 0 is also a type-1 entry of a 0x03 chunk
};

std::vector<uint8_t> build_raw_predicted(const RawPredicted& s) {
  RawStream r;
  r.header(1, s.minor);
  r.sequence_header(2);
  const uint64_t f0 = s.predicted_first ? r.frame(0x03, 0, {1, 2, 3}, 0, 1)
                                        : r.keyframe(0, {1, 2, 3}, 0);
  const uint64_t f1 = r.frame(s.chunk_type, 1, {4, 5}, 1, s.distance);
  const uint64_t end = r.bytes.size();
  r.index_and_footer({{uint8_t(s.predicted_first ? 1 : 0), 0, 0, f1 - f0,
                       uint32_t(s.predicted_first ? 1 : 0)},
                      {s.entry_type, 1, 0, end - f1, s.distance}});
  return r.bytes;
}

TEST(ContainerReaderV1_1, HandBuiltPredictedStreamMatchesTheSpec) {
  auto r = open_bytes(build_raw_predicted({}));
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->frames()[1].type, FrameType::kPredicted);
  EXPECT_EQ(r->frames()[1].reference, 0u);
  EXPECT_EQ(r->keyframe_at_or_before(1), 0u);
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{4, 5}));
  RawPredicted newer;  // a newer minor reads the same
  newer.minor = 4;
  EXPECT_TRUE(open_and_read_all(build_raw_predicted(newer)).ok());
}

TEST(ContainerReaderV1_1, PredictedEntryInA1_0StreamIsUnsupported) {
  RawPredicted s;
  s.minor = 0;
  auto r = open_bytes(build_raw_predicted(s));
  EXPECT_EQ(r.status().code(), StatusCode::kUnsupportedVersion) << r.status().to_string();
  EXPECT_NE(r.status().message().find("1.1"), std::string::npos) << r.status().to_string();
}

TEST(ContainerReaderV1_1, PredictedDistanceMustBeOne) {
  for (uint32_t distance : {0u, 2u, 1000u}) {
    RawPredicted s;
    s.distance = distance;
    auto r = open_bytes(build_raw_predicted(s));
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << distance;
    EXPECT_NE(r.status().message().find("distance 1, found " + std::to_string(distance)),
              std::string::npos)
        << r.status().to_string();
  }
  RawPredicted keyframe;  // and a keyframe entry with distance 1 stays corrupt
  keyframe.entry_type = 0;
  keyframe.chunk_type = 0x02;
  EXPECT_EQ(open_bytes(build_raw_predicted(keyframe)).status().code(),
            StatusCode::kCorruptStream);
}

TEST(ContainerReaderV1_1, FirstFrameMustBeAKeyframe) {
  RawPredicted s;
  s.predicted_first = true;
  auto r = open_bytes(build_raw_predicted(s));
  EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(r.status().message().find("first frame"), std::string::npos)
      << r.status().to_string();
}

// The index entry's type and the chunk's type must agree; read_frame() checks it.
TEST(ContainerReaderV1_1, IndexAndChunkTypeMustAgree) {
  RawPredicted keyframe_chunk;  // index says predicted, chunk is a keyframe
  keyframe_chunk.chunk_type = 0x02;
  RawPredicted predicted_chunk;  // index says keyframe, chunk is predicted
  predicted_chunk.entry_type = 0;
  predicted_chunk.distance = 0;
  for (const RawPredicted& s : {keyframe_chunk, predicted_chunk}) {
    auto r = open_bytes(build_raw_predicted(s));
    ASSERT_TRUE(r.ok()) << r.status().to_string();
    EXPECT_TRUE(r->read_frame(0).ok());
    auto bad = r->read_frame(1);
    EXPECT_EQ(bad.status().code(), StatusCode::kCorruptStream);
    EXPECT_NE(bad.status().message().find("the index says"), std::string::npos)
        << bad.status().to_string();
  }
}

TEST(ContainerReaderV1_1, PredictedChunkOutsideTheIndexIsCorrupt) {
  RawStream r;
  r.header(1, 1);
  r.sequence_header(1);
  const uint64_t f0 = r.keyframe(0, {1}, 0);
  const uint64_t end0 = r.bytes.size();
  r.frame(0x03, 1, {2}, 1, 1);  // a well-formed predicted chunk no entry points at
  r.index_and_footer({{0, 0, 0, end0 - f0}});
  auto opened = open_bytes(r.bytes);
  EXPECT_EQ(opened.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(opened.status().message().find("not in the frame index"), std::string::npos)
      << opened.status().to_string();
}

// Format 1.1 bytes that must decode forever: keyframe, predicted, keyframe, predicted.
const std::vector<uint8_t> kGoldenV1_1 = {
#include "golden_v1_1.inc"
};

std::vector<uint8_t> write_golden_v1_1() {
  MemorySink sink;
  ContainerWriter w(&sink);
  SequenceHeader h;
  h.frame_rate_num = 25;
  h.frame_rate_den = 1;
  h.quantization_bits = 11;
  h.compression_level = 7;
  h.gop = 2;
  h.encoder = "meshcache 0.1.0";
  h.settings = R"({"qp":11})";
  EXPECT_TRUE(w.begin(h).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, 0, 4, 2, std::vector<uint8_t>{'D', 'R', 'A'}).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kPredicted, 0, 4, 2, std::vector<uint8_t>{'P', '1'}).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kKeyframe, 2, 300, 500, std::vector<uint8_t>{1, 2}).ok());
  EXPECT_TRUE(w.add_frame(FrameType::kPredicted, 2, 301, 502, std::vector<uint8_t>{'P'}).ok());
  EXPECT_TRUE(w.finish({-1.0f, 0.0f, 0.5f}, {1.0f, 2.0f, 4.5f}).ok());
  return sink.take();
}

TEST(ContainerGoldenV1_1, DecodesAndIsReproducedByTheWriter) {
  ASSERT_EQ(kGoldenV1_1.size(), 193u);
  auto r = open_bytes(kGoldenV1_1);
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(r->format_minor(), 1);
  EXPECT_EQ(r->header().frame_count, 4u);
  EXPECT_EQ(r->header().gop, 2u);
  EXPECT_FALSE(r->metadata().has_value());
  const std::vector<FrameInfo> expected = {
      {0, FrameType::kKeyframe, 0, 4, 2, 90, 13},
      {1, FrameType::kPredicted, 0, 4, 2, 103, 12},
      {2, FrameType::kKeyframe, 2, 300, 500, 115, 14},
      {3, FrameType::kPredicted, 2, 301, 502, 129, 13}};
  EXPECT_EQ(r->frames(), expected);
  EXPECT_EQ(*r->read_frame(0), (std::vector<uint8_t>{'D', 'R', 'A'}));
  EXPECT_EQ(*r->read_frame(1), (std::vector<uint8_t>{'P', '1'}));
  EXPECT_EQ(*r->read_frame(2), (std::vector<uint8_t>{1, 2}));
  EXPECT_EQ(*r->read_frame(3), (std::vector<uint8_t>{'P'}));
  EXPECT_EQ(r->keyframe_at_or_before(1), 0u);
  EXPECT_EQ(r->keyframe_at_or_before(3), 2u);
  EXPECT_EQ(write_golden_v1_1(), kGoldenV1_1);
}

TEST(ContainerHostileV1_1, EveryTruncatedPrefixFailsCleanly) {
  const std::vector<uint8_t> full = write_predicted_stream(kKPPKPPP);
  for (size_t n = 0; n < full.size(); ++n) {
    std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
    std::copy(full.begin(), full.begin() + std::ptrdiff_t(n), block.get());
    auto source = std::make_unique<MemorySource>(
        MemorySource::view(std::span<const uint8_t>(block.get(), n)));
    auto r = ContainerReader::open(std::move(source));
    ASSERT_FALSE(r.ok()) << "prefix of " << n << " bytes opened";
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << r.status().to_string();
  }
}

// Every single-bit flip of the 1.1 golden stream is detected with a stream error. Without CRC
// checks (so that flips reach the type and distance checks) every flip must still either fail
// with a stream error or open, and then each frame reads or fails with a stream error.
TEST(ContainerHostileV1_1, EveryBitFlipIsDetected) {
  const std::vector<uint8_t> good = write_golden_v1_1();
  Limits no_crc;
  no_crc.verify_checksums = false;
  for (size_t byte = 0; byte < good.size(); ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      std::vector<uint8_t> bad = good;
      bad[byte] ^= uint8_t(1u << bit);
      const Status s = open_and_read_all(bad);
      ASSERT_FALSE(s.ok()) << "flip of byte " << byte << " bit " << bit << " went unnoticed";
      EXPECT_TRUE(is_stream_error(s.code())) << s.to_string();
      auto lax = open_bytes(bad, no_crc);
      if (!lax.ok()) {
        EXPECT_TRUE(is_stream_error(lax.status().code())) << lax.status().to_string();
        continue;
      }
      for (uint32_t i = 0; i < lax->frames().size(); ++i) {
        auto p = lax->read_frame(i);
        if (!p.ok()) {
          EXPECT_TRUE(is_stream_error(p.status().code())) << p.status().to_string();
        }
      }
    }
  }
}

TEST(ContainerHostileV1_1, EveryByteInvertedFailsCleanly) {
  const std::vector<uint8_t> good = write_predicted_stream(kKPPKPPP);
  for (size_t byte = 0; byte < good.size(); ++byte) {
    std::vector<uint8_t> bad = good;
    bad[byte] ^= 0xFF;
    const Status s = open_and_read_all(bad);
    ASSERT_FALSE(s.ok()) << "byte " << byte;
    EXPECT_TRUE(is_stream_error(s.code())) << s.to_string();
  }
}

}  // namespace
}  // namespace mc::fmt
