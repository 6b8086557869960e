// Tests of format/compression.h: zstd round trips and bounded decompression.
#include "format/compression.h"

#include <gtest/gtest.h>

#include <numeric>

namespace mc::fmt {
namespace {

std::vector<uint8_t> sample(size_t n) {
  std::vector<uint8_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = uint8_t((i * 7) % 13 + (i / 100));
  return v;
}

TEST(Zstd, RoundTrip) {
  const std::vector<uint8_t> input = sample(100000);
  auto packed = zstd_compress(input, 3);
  ASSERT_TRUE(packed.ok()) << packed.status().to_string();
  EXPECT_LT(packed->size(), input.size() / 10);
  auto unpacked = zstd_decompress(*packed, input.size());
  ASSERT_TRUE(unpacked.ok()) << unpacked.status().to_string();
  EXPECT_EQ(*unpacked, input);
}

TEST(Zstd, EmptyInputRoundTrips) {
  auto packed = zstd_compress({}, 1);
  ASSERT_TRUE(packed.ok());
  auto unpacked = zstd_decompress(*packed, 0);
  ASSERT_TRUE(unpacked.ok()) << unpacked.status().to_string();
  EXPECT_TRUE(unpacked->empty());
}

TEST(Zstd, OutputAboveTheLimitIsRefused) {
  const std::vector<uint8_t> input = sample(5000);
  auto packed = zstd_compress(input, 3);
  ASSERT_TRUE(packed.ok());
  EXPECT_EQ(zstd_decompress(*packed, 4999).status().code(), StatusCode::kLimitExceeded);
  EXPECT_TRUE(zstd_decompress(*packed, 5000).ok());
}

TEST(Zstd, BadLevelIsAnInvalidArgument) {
  EXPECT_EQ(zstd_compress(sample(10), 1000).status().code(), StatusCode::kInvalidArgument);
}

TEST(Zstd, GarbageTruncationAndTrailingBytesAreCorrupt) {
  const std::vector<uint8_t> input = sample(3000);
  auto packed = zstd_compress(input, 3);
  ASSERT_TRUE(packed.ok());
  EXPECT_EQ(zstd_decompress(sample(64), 1 << 20).status().code(), StatusCode::kCorruptStream);
  for (size_t n = 0; n < packed->size(); ++n) {
    std::vector<uint8_t> prefix(packed->begin(), packed->begin() + std::ptrdiff_t(n));
    auto r = zstd_decompress(prefix, 1 << 20);
    EXPECT_FALSE(r.ok()) << "prefix " << n;
  }
  std::vector<uint8_t> trailing = *packed;
  trailing.push_back(0);
  EXPECT_EQ(zstd_decompress(trailing, 1 << 20).status().code(), StatusCode::kCorruptStream);
}

}  // namespace
}  // namespace mc::fmt
