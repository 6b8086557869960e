#include "format/crc32c.h"

#include <gtest/gtest.h>

#include <string>

namespace mc::fmt {
namespace {

TEST(Crc32c, MatchesPublishedCheckValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32c(s.data(), s.size()), 0xE3069283u);
}

TEST(Crc32c, EmptyInputIsZero) { EXPECT_EQ(crc32c(nullptr, 0), 0u); }

TEST(Crc32c, IncrementalEqualsOneShot) {
  std::string s(1000, '\0');
  for (size_t i = 0; i < s.size(); ++i) s[i] = char(i * 31 + 7);
  const uint32_t whole = crc32c(s.data(), s.size());
  for (size_t cut : {0u, 1u, 7u, 8u, 9u, 500u, 999u, 1000u}) {
    uint32_t c = crc32c(s.data(), cut);
    c = crc32c(s.data() + cut, s.size() - cut, c);
    EXPECT_EQ(c, whole) << "cut at " << cut;
  }
}

TEST(Crc32c, DetectsSingleBitFlip) {
  std::string s = "meshcache chunk payload";
  const uint32_t good = crc32c(s.data(), s.size());
  s[5] ^= 0x10;
  EXPECT_NE(crc32c(s.data(), s.size()), good);
}

}  // namespace
}  // namespace mc::fmt
