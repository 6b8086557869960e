// Encoder + decoder round trips through the .mcs container: counts, quantization bound,
// determinism, random access, empty frames, bad input, and every truncated stream.
#include "codec/encoder.h"

#include <gtest/gtest.h>

#include "codec/decoder.h"
#include "format/byte_io.h"
#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

std::vector<uint8_t> encode_sequence(const std::vector<Mesh>& frames,
                                     const EncoderOptions& options = {}) {
  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, options);
  EXPECT_TRUE(encoder.ok()) << encoder.status().to_string();
  for (const Mesh& f : frames) EXPECT_TRUE(encoder->add_frame(f).ok());
  EXPECT_TRUE(encoder->finish().ok());
  return sink.take();
}

StatusOr<Decoder> open_bytes(std::vector<uint8_t> bytes) {
  return Decoder::open(std::make_unique<fmt::MemorySource>(std::move(bytes)));
}

TEST(Encoder, RoundTripWithinHalfQuantizationStep) {
  const std::vector<Mesh> frames = test::wobbling_spheres(6);
  auto decoder = open_bytes(encode_sequence(frames));
  ASSERT_TRUE(decoder.ok()) << decoder.status().to_string();
  ASSERT_EQ(decoder->frame_count(), frames.size());
  EXPECT_EQ(decoder->header().frame_count, frames.size());
  EXPECT_EQ(decoder->header().quantization_bits, 11);
  for (uint32_t i = 0; i < frames.size(); ++i) {
    auto mesh = decoder->decode_frame(i);
    ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
    EXPECT_EQ(mesh->vertex_count(), frames[i].vertex_count());
    EXPECT_EQ(mesh->triangle_count(), frames[i].triangle_count());
    const double bound = test::quantization_bound(frames[i], 11);
    EXPECT_LE(test::max_vertex_offset(*mesh, frames[i]), bound) << "frame " << i;
    EXPECT_LE(test::max_vertex_offset(frames[i], *mesh), bound) << "frame " << i;
  }
}

TEST(Encoder, HeaderBoundingBoxCoversAllFrames) {
  const std::vector<Mesh> frames = test::wobbling_spheres(4);
  Box3f all;
  for (const Mesh& f : frames) all.extend(bounding_box(f));
  auto decoder = open_bytes(encode_sequence(frames));
  ASSERT_TRUE(decoder.ok());
  EXPECT_EQ(decoder->header().bbox_min, all.min);
  EXPECT_EQ(decoder->header().bbox_max, all.max);
}

TEST(Encoder, EncodingTwiceGivesIdenticalBytes) {
  const std::vector<Mesh> frames = test::wobbling_spheres(5);
  EXPECT_EQ(encode_sequence(frames), encode_sequence(frames));
}

TEST(Encoder, RandomAccessMatchesSequentialDecoding) {
  const std::vector<Mesh> frames = test::wobbling_spheres(5);
  auto sequential = open_bytes(encode_sequence(frames));
  auto random = open_bytes(encode_sequence(frames));
  ASSERT_TRUE(sequential.ok() && random.ok());
  std::vector<Mesh> in_order;
  for (uint32_t i = 0; i < frames.size(); ++i) in_order.push_back(*sequential->decode_frame(i));
  for (uint32_t i : {4u, 1u, 3u, 0u, 2u, 4u}) {
    auto mesh = random->decode_frame(i);
    ASSERT_TRUE(mesh.ok());
    EXPECT_EQ(mesh->positions, in_order[i].positions);
    EXPECT_EQ(mesh->triangles, in_order[i].triangles);
  }
}

TEST(Encoder, StatsReportFrameAndDracoBytes) {
  const std::vector<Mesh> frames = test::wobbling_spheres(3);
  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, {});
  ASSERT_TRUE(encoder.ok());
  uint64_t frame_bytes = 0;
  for (const Mesh& f : frames) {
    FrameStats stats;
    ASSERT_TRUE(encoder->add_frame(f, &stats).ok());
    auto draco = encode_keyframe(f, {});
    ASSERT_TRUE(draco.ok());
    EXPECT_EQ(stats.draco_bytes, draco->size());
    EXPECT_GT(stats.bytes, stats.draco_bytes);       // chunk header + CRC
    EXPECT_LT(stats.bytes, stats.draco_bytes + 32);  // ... and not much more
    EXPECT_EQ(stats.vertices, f.vertex_count());
    frame_bytes += stats.bytes;
  }
  ASSERT_TRUE(encoder->finish().ok());
  EXPECT_GT(sink.size(), frame_bytes);
}

TEST(Encoder, EmptyFrameRoundTrips) {
  std::vector<Mesh> frames = test::wobbling_spheres(3);
  frames.insert(frames.begin() + 1, Mesh{});
  auto decoder = open_bytes(encode_sequence(frames));
  ASSERT_TRUE(decoder.ok());
  ASSERT_EQ(decoder->frame_count(), 4u);
  auto empty = decoder->decode_frame(1);
  ASSERT_TRUE(empty.ok()) << empty.status().to_string();
  EXPECT_TRUE(empty->empty());
  auto after = decoder->decode_frame(2);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after->triangle_count(), frames[2].triangle_count());
}

TEST(Encoder, RejectsNonFinitePositionsAndBadSettings) {
  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, {});
  ASSERT_TRUE(encoder.ok());
  Mesh bad = test::uv_sphere(1.0f, 6, 8);
  bad.positions[3][1] = std::nanf("");
  EXPECT_EQ(encoder->add_frame(bad).code(), StatusCode::kInvalidArgument);
  EncoderOptions options;
  options.keyframe.quantization_bits = 31;
  EXPECT_EQ(Encoder::create(&sink, options).status().code(), StatusCode::kInvalidArgument);
  for (double limit : {0.0, -0.5, 1.5, double(std::nanf(""))}) {
    EncoderOptions o;
    o.predicted_limit = limit;
    EXPECT_EQ(Encoder::create(&sink, o).status().code(), StatusCode::kInvalidArgument) << limit;
  }
}

TEST(Decoder, EveryTruncatedStreamFailsCleanly) {
  const std::vector<uint8_t> bytes = encode_sequence(test::wobbling_spheres(2));
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + long(n));  // fresh allocation
    auto decoder = open_bytes(std::move(prefix));
    ASSERT_FALSE(decoder.ok()) << "prefix of " << n << " bytes opened";
    EXPECT_EQ(decoder.status().code(), StatusCode::kCorruptStream) << decoder.status().to_string();
  }
}

TEST(Decoder, FlippedBytesNeverDecodeSilentlyWrong) {
  const std::vector<Mesh> frames = test::wobbling_spheres(2);
  const std::vector<uint8_t> bytes = encode_sequence(frames);
  auto reference = open_bytes(bytes);
  ASSERT_TRUE(reference.ok());
  std::vector<Mesh> good;
  for (uint32_t i = 0; i < 2; ++i) good.push_back(*reference->decode_frame(i));
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> flipped = bytes;
    flipped[i] ^= 0x5A;
    auto decoder = open_bytes(std::move(flipped));
    if (!decoder.ok()) continue;  // a clean error
    for (uint32_t f = 0; f < decoder->frame_count(); ++f) {
      auto mesh = decoder->decode_frame(f);
      if (!mesh.ok()) continue;
      // Anything that decodes must be the original frame: CRCs cover every byte that matters.
      EXPECT_EQ(mesh->positions, good[f].positions) << "byte " << i;
      EXPECT_EQ(mesh->triangles, good[f].triangles) << "byte " << i;
    }
  }
}

TEST(Decoder, FrameOutOfRangeIsInvalidArgument) {
  auto decoder = open_bytes(encode_sequence(test::wobbling_spheres(2)));
  ASSERT_TRUE(decoder.ok());
  EXPECT_EQ(decoder->decode_frame(2).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace mc
