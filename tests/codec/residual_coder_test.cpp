// Tests of codec/residual_coder.h: the contexts, round trips of deltas over their whole range
// in every context, the escape bound, and truncated input.
#include "codec/residual_coder.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

namespace mc {
namespace {

struct Coded {
  int64_t delta;
  ResidualContext context;
};

std::vector<uint8_t> encode(const std::vector<Coded>& values) {
  ResidualEncoder enc;
  for (const Coded& v : values) enc.put(v.delta, v.context);
  return enc.finish();
}

// Decodes as many deltas as `values` holds; the first error, or the finish() status.
Status decode(std::span<const uint8_t> bytes, const std::vector<Coded>& values,
              std::vector<int64_t>* out) {
  ResidualDecoder dec(bytes);
  for (const Coded& v : values) {
    auto d = dec.get(v.context);
    if (!d.ok()) return d.status();
    out->push_back(*d);
  }
  return dec.finish();
}

ResidualContext random_context(std::mt19937& rng) {
  return make_residual_context(int(rng() % kResidualComponents), rng() % 4, rng() % 3,
                               int64_t(rng() % 3) - 1);
}

TEST(ResidualCoder, ContextsFromTheNeighbours) {
  ResidualContext c = make_residual_context(0, 0, 0, 0);
  EXPECT_EQ(c.zero, 3);  // no neighbours
  EXPECT_EQ(c.sign, 1);
  c = make_residual_context(2, 5, 0, 0);
  EXPECT_EQ(c.component, 2);
  EXPECT_EQ(c.zero, 0);
  EXPECT_EQ(make_residual_context(1, 5, 1, -7).zero, 1);
  EXPECT_EQ(make_residual_context(1, 5, 1, -7).sign, 0);
  EXPECT_EQ(make_residual_context(3, 5, 4, 9).zero, 2);
  EXPECT_EQ(make_residual_context(3, 5, 4, 9).sign, 2);
}

TEST(ResidualCoder, DeltasRoundTripInEveryContext) {
  std::mt19937 rng(1);
  std::vector<Coded> values;
  const int64_t edges[] = {0,
                           1,
                           -1,
                           kUnaryBins,
                           kUnaryBins + 1,
                           kUnaryBins + 2,
                           -(kUnaryBins + 1),
                           (int64_t(1) << 31),
                           -(int64_t(1) << 31),
                           kMaxResidualDelta,
                           -kMaxResidualDelta,
                           kMaxResidualDelta - 1};
  for (int64_t e : edges)
    for (int k = 0; k < 20; ++k) values.push_back({e, random_context(rng)});
  for (int i = 0; i < 50000; ++i) {
    const uint32_t kind = uint32_t(rng() % 10);
    int64_t d = kind < 6   ? int64_t(rng() % 7) - 3                              // typical
                : kind < 9 ? int64_t(rng() % 200) - 100                          // escapes
                           : int64_t(uint64_t(rng()) << 1 | (rng() & 1)) - kMaxResidualDelta;
    if (d > kMaxResidualDelta || d < -kMaxResidualDelta) d = 0;
    values.push_back({d, random_context(rng)});
  }
  const std::vector<uint8_t> bytes = encode(values);
  std::vector<int64_t> decoded;
  const Status s = decode(bytes, values, &decoded);
  ASSERT_TRUE(s.ok()) << s.to_string();
  ASSERT_EQ(decoded.size(), values.size());
  for (size_t i = 0; i < values.size(); ++i) ASSERT_EQ(decoded[i], values[i].delta) << i;
}

// An escape prefix of 33 ones is longer than any delta needs: corrupt, after bounded work.
TEST(ResidualCoder, OverlongEscapeIsCorrupt) {
  const ResidualContext c = make_residual_context(0, 1, 1, 1);
  ResidualModels m;  // the decoder's initial models, driven by hand
  fmt::RangeEncoder enc;
  enc.encode_bit(m.zero[0][c.zero], 1);
  enc.encode_bit(m.sign[0][c.sign], 0);
  for (int bin = 0; bin < kUnaryBins; ++bin) enc.encode_bit(m.magnitude[0][bin], 1);
  for (int i = 0; i < 33; ++i) enc.encode_bypass(1, 1);
  enc.encode_bypass(0, 1);
  const std::vector<uint8_t> bytes = enc.finish();
  ResidualDecoder dec(bytes);
  auto d = dec.get(c);
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().code(), StatusCode::kCorruptStream);
  // 32 ones still decode (a value no residual can use; the caller's range check rejects it).
  ResidualModels m2;
  fmt::RangeEncoder enc2;
  enc2.encode_bit(m2.zero[0][c.zero], 1);
  enc2.encode_bit(m2.sign[0][c.sign], 1);
  for (int bin = 0; bin < kUnaryBins; ++bin) enc2.encode_bit(m2.magnitude[0][bin], 1);
  for (int i = 0; i < 32; ++i) enc2.encode_bypass(1, 1);
  enc2.encode_bypass(0, 1);
  enc2.encode_bypass(0xFFFFFFFFu, 32);
  const std::vector<uint8_t> bytes2 = enc2.finish();
  ResidualDecoder dec2(bytes2);
  auto d2 = dec2.get(c);
  ASSERT_TRUE(d2.ok()) << d2.status().to_string();
  EXPECT_EQ(*d2, -((int64_t(1) << 33) - 1 + kUnaryBins));
  EXPECT_TRUE(dec2.finish().ok());
}

TEST(ResidualCoder, EveryTruncationFails) {
  std::mt19937 rng(2);
  std::vector<Coded> values;
  for (int i = 0; i < 2000; ++i) values.push_back({int64_t(rng() % 21) - 10, random_context(rng)});
  const std::vector<uint8_t> bytes = encode(values);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
    std::copy(bytes.begin(), bytes.begin() + std::ptrdiff_t(n), block.get());
    std::vector<int64_t> decoded;
    EXPECT_FALSE(decode(std::span<const uint8_t>(block.get(), n), values, &decoded).ok())
        << "prefix " << n;
  }
}

TEST(ResidualCoder, NothingPutIsNoBytes) {
  ResidualEncoder enc;
  EXPECT_TRUE(enc.finish().empty());
}

}  // namespace
}  // namespace mc
