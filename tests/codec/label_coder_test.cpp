// Tests of codec/label_coder.h: labels round-trip on grids and on hostile triangle lists, patch
// labels cost a fraction of their runs, and damaged bytes fail as corrupt.
#include "codec/label_coder.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

// Labels of square patches of `side` quads, label 0 in every `hole`-th patch.
std::vector<uint32_t> patch_labels(uint32_t w, uint32_t h, uint32_t side, uint32_t hole,
                                   uint32_t* patches) {
  std::vector<uint32_t> out;
  const uint32_t across = (w + side - 1) / side;
  *patches = across * ((h + side - 1) / side);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      const uint32_t p = (y / side) * across + x / side;
      const uint32_t l = hole != 0 && p % hole == hole - 1 ? 0 : p + 1;
      out.push_back(l);
      out.push_back(l);
    }
  return out;
}

void expect_round_trip(std::span<const Triangle> t, const std::vector<uint32_t>& labels,
                       uint32_t patches) {
  const std::vector<uint8_t> bytes = encode_context_labels(t, labels, patches);
  auto decoded = decode_context_labels(t, patches, bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(*decoded, labels);
}

TEST(LabelCoder, PatchesRoundTripInFewerBytesThanTheirRuns) {
  const std::vector<Triangle> t = test::quad_grid(120, 80);
  uint32_t patches = 0;
  const std::vector<uint32_t> labels = patch_labels(120, 80, 12, 7, &patches);
  ASSERT_GT(patches, 16u);  // more patches than the recent list holds
  expect_round_trip(t, labels, patches);
  // The runs of the 1.5 coding: one per patch per row, two varints (2 bytes) each before zstd.
  // A patch boundary crossed by a row costs less than a byte here.
  size_t runs = 1;
  for (size_t i = 1; i < labels.size(); ++i) runs += labels[i] != labels[i - 1];
  const size_t coded = encode_context_labels(t, labels, patches).size();
  EXPECT_LT(coded, runs) << coded << " bytes for " << runs << " runs";
}

TEST(LabelCoder, RandomLabelsRoundTrip) {
  std::mt19937 rng(3);
  const std::vector<Triangle> t = test::quad_grid(40, 30);
  for (uint32_t patches : {0u, 1u, 2u, 15u, 16u, 17u, 300u, 5000u}) {
    std::vector<uint32_t> labels(t.size());
    for (uint32_t& l : labels) l = uint32_t(rng() % (uint64_t(patches) + 1));
    expect_round_trip(t, labels, patches);
    // Runs of one label with rare changes exercise the candidates more than the escapes.
    uint32_t l = 0;
    for (uint32_t& x : labels) {
      if (rng() % 40 == 0) l = uint32_t(rng() % (uint64_t(patches) + 1));
      x = l;
    }
    expect_round_trip(t, labels, patches);
  }
}

TEST(LabelCoder, HostileTrianglesRoundTrip) {
  // Degenerate triangles, repeated triangles, an edge shared by five triangles, a vertex in
  // every triangle, triangles listed before their neighbours.
  std::vector<Triangle> t = {{0, 0, 0}, {0, 1, 1}, {0, 1, 2}, {0, 1, 2}, {1, 0, 3},
                             {0, 1, 4}, {0, 1, 5}, {9, 8, 7}, {0, 8, 9}, {0, 6, 7}};
  std::mt19937 rng(5);
  for (int round = 0; round < 50; ++round) {
    std::vector<uint32_t> labels(t.size());
    for (uint32_t& l : labels) l = uint32_t(rng() % 4);
    expect_round_trip(t, labels, 3);
  }
}

TEST(LabelCoder, NoTriangles) {
  EXPECT_TRUE(encode_context_labels({}, {}, 3).empty());
  auto empty = decode_context_labels({}, 3, {});
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
  const uint8_t stray[] = {1, 2, 3, 4};
  EXPECT_EQ(decode_context_labels({}, 3, stray).status().code(), StatusCode::kCorruptStream);
}

TEST(LabelCoder, DamagedBytesFailAsCorrupt) {
  const std::vector<Triangle> t = test::quad_grid(30, 20);
  uint32_t patches = 0;
  const std::vector<uint32_t> labels = patch_labels(30, 20, 5, 4, &patches);
  const std::vector<uint8_t> bytes = encode_context_labels(t, labels, patches);
  ASSERT_GT(bytes.size(), 8u);
  // Truncated, or with a byte appended: the range decoder must use exactly its bytes.
  for (size_t cut = 0; cut < bytes.size(); ++cut) {
    auto r = decode_context_labels(t, patches, std::span(bytes).first(cut));
    if (r.ok()) {
      ADD_FAILURE() << "cut at " << cut << " decoded";
    } else {
      EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream);
    }
  }
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(decode_context_labels(t, patches, longer).status().code(), StatusCode::kCorruptStream);
  // Flipped bits decode to other labels or fail as corrupt, never to labels out of range.
  std::mt19937 rng(9);
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[rng() % bad.size()] ^= uint8_t(1u << (rng() % 8));
    auto r = decode_context_labels(t, patches, bad);
    if (!r.ok()) {
      EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream);
      continue;
    }
    for (uint32_t l : *r) ASSERT_LE(l, patches);
  }
}

TEST(LabelCoder, ExplicitLabelAbovePatchesIsCorrupt) {
  // One triangle: no candidates, and label 25 is not among the recent labels 0..15, so it is
  // coded explicitly in bit_width(31) = 5 bypass bits. Read with P = 24 (also 5 bits) it is a
  // label above P; with P = 31 it decodes.
  const std::vector<Triangle> t = {{0, 1, 2}};
  const std::vector<uint32_t> labels = {25};
  const std::vector<uint8_t> bytes = encode_context_labels(t, labels, 31);
  auto ok = decode_context_labels(t, 31, bytes);
  ASSERT_TRUE(ok.ok()) << ok.status().to_string();
  EXPECT_EQ(*ok, labels);
  auto bad = decode_context_labels(t, 24, bytes);
  EXPECT_EQ(bad.status().code(), StatusCode::kCorruptStream);
  EXPECT_NE(bad.status().to_string().find("label 25 coded explicitly"), std::string::npos)
      << bad.status().to_string();
}

}  // namespace
}  // namespace mc
