// Tests of format/range_coder.h: round trips of adaptive and bypass bits (random, skewed,
// carry-heavy), the exact bytes of a fixed sequence (spec/FORMAT.md "Range decoder" test
// vector), and untrusted input: every truncation and trailing byte is reported, and garbage
// decodes to a bounded result without crashing.
#include "format/range_coder.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

namespace mc::fmt {
namespace {

// One coding step: an adaptive bit with model `model`, or `count` bypass bits of `value`.
struct Symbol {
  int model = 0;  // -1: bypass
  uint32_t value = 0;
  int count = 1;
};

std::vector<uint8_t> encode(const std::vector<Symbol>& symbols, size_t models) {
  std::vector<BitModel> m(models);
  RangeEncoder enc;
  for (const Symbol& s : symbols) {
    if (s.model < 0)
      enc.encode_bypass(s.value, s.count);
    else
      enc.encode_bit(m[size_t(s.model)], int(s.value));
  }
  return enc.finish();
}

// Decodes the same shape of symbols; returns the decoded values and the finish() status.
std::pair<std::vector<uint32_t>, Status> decode(std::span<const uint8_t> bytes,
                                               const std::vector<Symbol>& shape,
                                               size_t models) {
  std::vector<BitModel> m(models);
  RangeDecoder dec(bytes);
  std::vector<uint32_t> out;
  out.reserve(shape.size());
  for (const Symbol& s : shape)
    out.push_back(s.model < 0 ? dec.decode_bypass(s.count)
                              : uint32_t(dec.decode_bit(m[size_t(s.model)])));
  return {out, dec.finish()};
}

std::vector<uint32_t> values(const std::vector<Symbol>& symbols) {
  std::vector<uint32_t> v;
  for (const Symbol& s : symbols) v.push_back(s.value);
  return v;
}

// Random symbols: adaptive bits drawn with per-model probabilities from very skewed to even,
// and bypass fields of 0-32 bits.
std::vector<Symbol> random_symbols(uint32_t seed, size_t n, size_t models) {
  std::mt19937 rng(seed);
  std::vector<double> p1(models);
  for (size_t k = 0; k < models; ++k) p1[k] = std::pow(0.5, double(k % 12));
  std::vector<Symbol> s;
  for (size_t i = 0; i < n; ++i) {
    Symbol x;
    if (rng() % 8 == 0) {
      x.model = -1;
      x.count = int(rng() % 33);
      x.value = x.count == 0 ? 0 : uint32_t(rng()) >> (32 - x.count);
    } else {
      x.model = int(rng() % models);
      x.value = std::uniform_real_distribution<double>(0, 1)(rng) < p1[size_t(x.model)];
    }
    s.push_back(x);
  }
  return s;
}

TEST(RangeCoder, RandomSymbolsRoundTrip) {
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const std::vector<Symbol> s = random_symbols(seed, 20000, 24);
    const std::vector<uint8_t> bytes = encode(s, 24);
    auto [decoded, status] = decode(bytes, s, 24);
    EXPECT_TRUE(status.ok()) << "seed " << seed << ": " << status.to_string();
    EXPECT_EQ(decoded, values(s)) << "seed " << seed;
  }
}

TEST(RangeCoder, AdversarialStreamsRoundTrip) {
  std::vector<std::vector<Symbol>> cases;
  cases.push_back(std::vector<Symbol>(100000, Symbol{0, 0, 1}));  // the likely bit, forever
  cases.push_back(std::vector<Symbol>(100000, Symbol{0, 1, 1}));  // one model, always 1
  std::vector<Symbol> against;  // the unlikely bit after each adaptation towards the other
  for (int i = 0; i < 20000; ++i) {
    for (int k = 0; k < 40; ++k) against.push_back({0, 0, 1});
    against.push_back({0, 1, 1});
  }
  cases.push_back(against);
  std::vector<Symbol> alternating;
  for (int i = 0; i < 50000; ++i) alternating.push_back({0, uint32_t(i & 1), 1});
  cases.push_back(alternating);
  // All-ones bypass bits keep low just under a byte boundary: long runs of pending 0xFF bytes,
  // then carries into them.
  std::vector<Symbol> carries;
  for (int i = 0; i < 3000; ++i) {
    carries.push_back({-1, 0xFFFFFFFFu, 32});
    if (i % 97 == 0) carries.push_back({0, 1, 1});
  }
  cases.push_back(carries);
  cases.push_back({{-1, 0, 32}, {-1, 0xFFFFFFFFu, 32}, {-1, 0x80000001u, 32}, {-1, 0, 0}});
  for (size_t c = 0; c < cases.size(); ++c) {
    const std::vector<uint8_t> bytes = encode(cases[c], 1);
    auto [decoded, status] = decode(bytes, cases[c], 1);
    EXPECT_TRUE(status.ok()) << "case " << c << ": " << status.to_string();
    EXPECT_EQ(decoded, values(cases[c])) << "case " << c;
  }
  // The carry case did write runs of 0xFF.
  const std::vector<uint8_t> bytes = encode(cases[4], 1);
  size_t run = 0, longest = 0;
  for (uint8_t b : bytes) longest = std::max(longest, run = b == 0xFF ? run + 1 : 0);
  EXPECT_GE(longest, 8u);
}

TEST(RangeCoder, SkewedBitsCostLittle) {
  const std::vector<Symbol> s(80000, Symbol{0, 0, 1});
  // At the bound 4065/4096 a likely bit costs 0.011 bits: 80000 bits in about 110 bytes.
  EXPECT_LT(encode(s, 1).size(), 130u);
}

TEST(RangeCoder, ModelStaysInsideItsBounds) {
  BitModel zero, one;
  RangeEncoder enc;
  for (int i = 0; i < 1000; ++i) {
    enc.encode_bit(zero, 0);
    enc.encode_bit(one, 1);
  }
  EXPECT_EQ(zero.p0, 4065);
  EXPECT_EQ(one.p0, 31);
}

TEST(RangeCoder, NothingCodedIsNoBytes) {
  RangeEncoder enc;
  EXPECT_TRUE(enc.finish().empty());
  enc.encode_bypass(0, 0);  // zero bits code nothing either
  EXPECT_TRUE(enc.finish().empty());
  // A decoder always reads 4 bytes: an empty input is truncated.
  RangeDecoder dec({});
  EXPECT_EQ(dec.finish().code(), StatusCode::kCorruptStream);
}

TEST(RangeCoder, FinishResetsTheEncoder) {
  const std::vector<Symbol> s = random_symbols(7, 500, 4);
  std::vector<BitModel> m1(4), m2(4);
  RangeEncoder enc;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<BitModel>& m = pass == 0 ? m1 : m2;
    for (const Symbol& x : s)
      x.model < 0 ? enc.encode_bypass(x.value, x.count)
                  : enc.encode_bit(m[size_t(x.model)], int(x.value));
    EXPECT_EQ(enc.finish(), encode(s, 4)) << "pass " << pass;
  }
}

// The bytes of a fixed sequence, also given in spec/FORMAT.md ("Range decoder"): bits
// 0,0,0,1,1,0,1 with one model, then the bypass field 0b101 (3 bits), then bit 0 with a fresh
// model.
TEST(RangeCoder, KnownBytes) {
  const std::vector<Symbol> s = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 1, 1}, {0, 1, 1},
                                 {0, 0, 1}, {0, 1, 1}, {-1, 5, 3}, {1, 0, 1}};
  const std::vector<uint8_t> expected = {0x1E, 0xAF, 0xBD, 0x55, 0x80};
  EXPECT_EQ(encode(s, 2), expected);
  auto [decoded, status] = decode(expected, s, 2);
  EXPECT_TRUE(status.ok()) << status.to_string();
  EXPECT_EQ(decoded, values(s));
}

// Every proper prefix, each in its own allocation so the address sanitizer sees any
// over-read, decodes the same number of symbols without crashing, and finish() reports it.
TEST(RangeCoder, EveryTruncationIsReported) {
  const std::vector<Symbol> s = random_symbols(3, 3000, 8);
  const std::vector<uint8_t> bytes = encode(s, 8);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
    std::copy(bytes.begin(), bytes.begin() + std::ptrdiff_t(n), block.get());
    auto [decoded, status] = decode(std::span<const uint8_t>(block.get(), n), s, 8);
    EXPECT_EQ(status.code(), StatusCode::kCorruptStream) << "prefix " << n;
  }
  std::vector<uint8_t> trailing = bytes;
  trailing.push_back(0);
  auto [decoded, status] = decode(trailing, s, 8);
  EXPECT_EQ(decoded, values(s));  // the extra byte is never read...
  EXPECT_EQ(status.code(), StatusCode::kCorruptStream);  // ...and reported
}

// Garbage of any length decodes any number of symbols: a bounded result, never a crash.
TEST(RangeCoder, GarbageDecodesToABoundedResult) {
  std::mt19937 rng(11);
  const std::vector<Symbol> shape = random_symbols(5, 5000, 8);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<uint8_t> garbage(rng() % 64);
    for (uint8_t& b : garbage) b = uint8_t(rng());
    if (trial == 0) garbage.assign(16, 0xFF);  // code above the range from the start
    auto [decoded, status] = decode(garbage, shape, 8);
    EXPECT_EQ(decoded.size(), shape.size());
    for (size_t i = 0; i < shape.size(); ++i) {
      if (shape[i].model >= 0) {
        EXPECT_LE(decoded[i], 1u);
      }
    }
    EXPECT_FALSE(status.ok());  // far too short for 5000 symbols
  }
}

}  // namespace
}  // namespace mc::fmt
