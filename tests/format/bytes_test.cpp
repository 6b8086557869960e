// Tests of format/bytes.h: little-endian integers, floats, LEB128 varints, bounds-checked
// reads and UTF-8 validation.
#include "format/bytes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace mc::fmt {
namespace {

TEST(Bytes, FixedWidthIsLittleEndian) {
  ByteWriter w;
  w.put_u8(0x01);
  w.put_u16(0x0302);
  w.put_u32(0x07060504);
  w.put_u64(0x0F0E0D0C0B0A0908ull);
  const std::vector<uint8_t> expected = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  EXPECT_EQ(std::vector<uint8_t>(w.bytes().begin(), w.bytes().end()), expected);

  ByteReader r(w.bytes());
  EXPECT_EQ(*r.read_u8(), 0x01);
  EXPECT_EQ(*r.read_u16(), 0x0302);
  EXPECT_EQ(*r.read_u32(), 0x07060504u);
  EXPECT_EQ(*r.read_u64(), 0x0F0E0D0C0B0A0908ull);
  EXPECT_TRUE(r.at_end());
}

TEST(Bytes, FloatRoundTripsBitExactly) {
  ByteWriter w;
  const float values[] = {0.0f, -0.0f, 1.5f, -3.25e-20f, std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::denorm_min()};
  for (float v : values) w.put_f32(v);
  EXPECT_EQ(w.size(), 4 * std::size(values));
  EXPECT_EQ(w.bytes()[4 * 2 + 3], 0x3F);  // 1.5f = 0x3FC00000, high byte last
  ByteReader r(w.bytes());
  for (float v : values) {
    const float got = *r.read_f32();
    EXPECT_EQ(std::signbit(got), std::signbit(v));
    EXPECT_EQ(got, v);
  }
}

TEST(Bytes, VarintEncodingsAreCanonicalLeb128) {
  struct Case {
    uint64_t value;
    std::vector<uint8_t> bytes;
  };
  const Case cases[] = {
      {0, {0x00}},
      {1, {0x01}},
      {127, {0x7F}},
      {128, {0x80, 0x01}},
      {300, {0xAC, 0x02}},
      {16384, {0x80, 0x80, 0x01}},
      {UINT32_MAX, {0xFF, 0xFF, 0xFF, 0xFF, 0x0F}},
      {UINT64_MAX, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01}},
  };
  for (const Case& c : cases) {
    ByteWriter w;
    w.put_varint(c.value);
    EXPECT_EQ(std::vector<uint8_t>(w.bytes().begin(), w.bytes().end()), c.bytes) << c.value;
    EXPECT_EQ(varint_size(c.value), c.bytes.size());
    ByteReader r(c.bytes);
    auto v = r.read_varint();
    ASSERT_TRUE(v.ok()) << v.status().to_string();
    EXPECT_EQ(*v, c.value);
    EXPECT_TRUE(r.at_end());
  }
}

StatusCode varint_error(std::vector<uint8_t> bytes) {
  ByteReader r(bytes);
  return r.read_varint().status().code();
}

TEST(Bytes, MalformedVarintsAreRejected) {
  EXPECT_EQ(varint_error({}), StatusCode::kCorruptStream);
  EXPECT_EQ(varint_error({0x80}), StatusCode::kCorruptStream);        // truncated
  EXPECT_EQ(varint_error({0x80, 0x00}), StatusCode::kCorruptStream);  // overlong zero
  EXPECT_EQ(varint_error({0xFF, 0x80, 0x00}), StatusCode::kCorruptStream);
  // Eleven bytes, and ten bytes whose last one carries more than bit 63.
  EXPECT_EQ(varint_error(std::vector<uint8_t>(10, 0x80)), StatusCode::kCorruptStream);
  std::vector<uint8_t> too_big(9, 0xFF);
  too_big.push_back(0x02);
  EXPECT_EQ(varint_error(too_big), StatusCode::kCorruptStream);
}

TEST(Bytes, Varint32RejectsValuesAbove32Bits) {
  const std::vector<uint8_t> big = {0x80, 0x80, 0x80, 0x80, 0x10};  // 2^32
  ByteReader r(big);
  auto v = r.read_varint32();
  EXPECT_EQ(v.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(v.status().message().find("32 bits"), std::string::npos);
}

TEST(Bytes, SignedVarintsUseZigZag) {
  EXPECT_EQ(zigzag_encode(0), 0u);
  EXPECT_EQ(zigzag_encode(-1), 1u);
  EXPECT_EQ(zigzag_encode(1), 2u);
  EXPECT_EQ(zigzag_encode(-2), 3u);
  EXPECT_EQ(zigzag_encode(INT64_MAX), UINT64_MAX - 1);
  EXPECT_EQ(zigzag_encode(INT64_MIN), UINT64_MAX);
  const int64_t values[] = {0, -1, 1, -64, 63, -65, 1000000, INT64_MIN, INT64_MAX};
  ByteWriter w;
  for (int64_t v : values) w.put_svarint(v);
  EXPECT_EQ(w.bytes()[1], 0x01);  // -1 takes one byte
  ByteReader r(w.bytes());
  for (int64_t v : values) {
    auto got = r.read_svarint();
    ASSERT_TRUE(got.ok()) << got.status().to_string();
    EXPECT_EQ(*got, v);
  }
  EXPECT_TRUE(r.at_end());
}

TEST(Bytes, ReadsPastTheEndFailWithTheOffset) {
  const std::vector<uint8_t> bytes = {1, 2, 3};
  ByteReader r(bytes, 100);
  EXPECT_EQ(*r.read_u16(), 0x0201);
  auto v = r.read_u32();
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(v.status().message().find("offset 102"), std::string::npos)
      << v.status().message();
  EXPECT_EQ(r.position(), 2u);  // a failed read consumes nothing
  EXPECT_FALSE(r.read_bytes(2).ok());
  EXPECT_FALSE(r.skip(2).ok());
  EXPECT_FALSE(r.read_bytes(UINT64_MAX).ok());
  auto tail = r.read_bytes(1);
  ASSERT_TRUE(tail.ok());
  EXPECT_EQ((*tail)[0], 3);
  EXPECT_FALSE(r.read_u8().ok());
}

TEST(Bytes, PatchU32OverwritesInPlace) {
  ByteWriter w;
  w.put_u32(0);
  w.put_u8(9);
  w.patch_u32(0, 0xAABBCCDD);
  ByteReader r(w.bytes());
  EXPECT_EQ(*r.read_u32(), 0xAABBCCDDu);
  EXPECT_EQ(*r.read_u8(), 9);
}

TEST(Bytes, Utf8Validation) {
  EXPECT_TRUE(is_valid_utf8(std::string_view("")));
  EXPECT_TRUE(is_valid_utf8(std::string_view("{\"name\": \"horse\"}")));
  EXPECT_TRUE(is_valid_utf8(std::string_view("gr\xC3\xBC\xC3\x9F \xE2\x82\xAC \xF0\x9F\x90\xB4")));
  EXPECT_TRUE(is_valid_utf8(std::string_view("\xF4\x8F\xBF\xBF")));  // U+10FFFF
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xC3")));             // truncated
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xC0\xAF")));         // overlong '/'
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xE0\x80\xAF")));     // overlong
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xED\xA0\x80")));     // surrogate D800
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xF4\x90\x80\x80")));  // above U+10FFFF
  EXPECT_FALSE(is_valid_utf8(std::string_view("\x80")));             // lone continuation
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xE2\x82x")));        // bad continuation
  EXPECT_FALSE(is_valid_utf8(std::string_view("\xFF")));
}

}  // namespace
}  // namespace mc::fmt
