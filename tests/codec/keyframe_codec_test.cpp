#include "codec/keyframe_codec.h"

#include <gtest/gtest.h>

#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

TEST(KeyframeCodec, RoundTripKeepsCountsAndQuantizationBound) {
  const Mesh mesh = test::uv_sphere(2.0f, 12, 20);
  for (int qp : {8, 11, 14}) {
    auto payload = encode_keyframe(mesh, {qp, 7});
    ASSERT_TRUE(payload.ok()) << payload.status().to_string();
    auto decoded = decode_keyframe(*payload);
    ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
    EXPECT_EQ(decoded->vertex_count(), mesh.vertex_count());
    EXPECT_EQ(decoded->triangle_count(), mesh.triangle_count());
    const double half_step = test::quantization_bound(mesh, qp);
    EXPECT_LE(test::max_vertex_offset(*decoded, mesh), half_step) << "qp " << qp;
    EXPECT_LE(test::max_vertex_offset(mesh, *decoded), half_step) << "qp " << qp;
  }
}

TEST(KeyframeCodec, HigherQuantizationCostsMoreBytes) {
  const Mesh mesh = test::uv_sphere(1.0f, 16, 24);
  auto coarse = encode_keyframe(mesh, {8, 7});
  auto fine = encode_keyframe(mesh, {14, 7});
  ASSERT_TRUE(coarse.ok() && fine.ok());
  EXPECT_LT(coarse->size(), fine->size());
}

TEST(KeyframeCodec, EncodingIsDeterministic) {
  const Mesh mesh = test::uv_sphere(1.0f, 9, 13);
  auto a = encode_keyframe(mesh, {11, 7});
  auto b = encode_keyframe(mesh, {11, 7});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
}

TEST(KeyframeCodec, EmptyMeshIsEmptyPayload) {
  auto payload = encode_keyframe(Mesh{}, {});
  ASSERT_TRUE(payload.ok());
  EXPECT_TRUE(payload->empty());
  auto decoded = decode_keyframe(*payload);
  ASSERT_TRUE(decoded.ok());
  EXPECT_TRUE(decoded->empty());
}

TEST(KeyframeCodec, RejectsBadSettingsAndIndices) {
  const Mesh mesh = test::uv_sphere(1.0f, 6, 8);
  EXPECT_EQ(encode_keyframe(mesh, {0, 7}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(encode_keyframe(mesh, {11, 11}).status().code(), StatusCode::kInvalidArgument);
  Mesh broken = mesh;
  broken.triangles[0][1] = 100000;
  EXPECT_EQ(encode_keyframe(broken, {}).status().code(), StatusCode::kInvalidArgument);
}

TEST(KeyframeCodec, EveryTruncatedPayloadFailsCleanly) {
  const Mesh mesh = test::uv_sphere(1.0f, 8, 12);
  auto payload = encode_keyframe(mesh, {11, 7});
  ASSERT_TRUE(payload.ok());
  for (size_t n = 1; n < payload->size(); ++n) {
    // A fresh allocation of exactly n bytes, so the address sanitizer sees any over-read.
    std::vector<uint8_t> prefix(payload->begin(), payload->begin() + long(n));
    auto decoded = decode_keyframe(prefix);
    if (decoded.ok()) continue;  // Draco may decode a prefix that ends in padding
    EXPECT_EQ(decoded.status().code(), StatusCode::kCorruptStream) << "prefix " << n;
  }
}

TEST(KeyframeCodec, GarbageIsCorruptStream) {
  std::vector<uint8_t> garbage(200);
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = uint8_t(i * 37 + 11);
  EXPECT_EQ(decode_keyframe(garbage).status().code(), StatusCode::kCorruptStream);
}

}  // namespace
}  // namespace mc
