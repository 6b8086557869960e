// The coded strip (codec/seam_strip.h, spec/FORMAT.md "Strip coding"): the remainder triangles
// that touch the reused region, coded as references to the decoded frame's vertices (format
// 1.5).
#include "codec/seam_strip.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "codec/seam_fill.h"

namespace mc {
namespace {

// A cylinder of `rings` rings: ring j has counts[j] vertices around it, numbered ring after
// ring. Neighbouring rings are joined by a band of triangles (oriented outward), each band as
// a zipper that advances on the ring whose next vertex is nearer in angle.
struct Cylinder {
  std::vector<uint32_t> first;               // first vertex of each ring
  std::vector<std::vector<Triangle>> bands;  // bands[j]: between rings j and j + 1
  uint32_t vertices = 0;
};

Cylinder cylinder(const std::vector<uint32_t>& counts) {
  Cylinder c;
  for (uint32_t n : counts) {
    c.first.push_back(c.vertices);
    c.vertices += n;
  }
  for (size_t j = 0; j + 1 < counts.size(); ++j) {
    const uint32_t n = counts[j], m = counts[j + 1];
    auto low = [&](uint32_t i) { return c.first[j] + i % n; };
    auto high = [&](uint32_t i) { return c.first[j + 1] + i % m; };
    std::vector<Triangle> band;
    uint32_t a = 0, b = 0;  // steps taken on each ring
    while (a < n || b < m) {
      // Advance on the ring whose next vertex comes first in angle (a/n against b/m).
      const bool on_low = b == m || (a < n && uint64_t(a + 1) * m <= uint64_t(b + 1) * n);
      if (on_low) {
        band.push_back({low(a), low(a + 1), high(b)});
        ++a;
      } else {
        band.push_back({low(a), high(b + 1), high(b)});
        ++b;
      }
    }
    c.bands.push_back(band);
  }
  return c;
}

// The cylinder's rings 0..2 reused (its first vertices), the band between rings 2 and 3 the
// strip, the bands above the remainder.
struct Band {
  Cylinder cyl;
  std::vector<uint64_t> boundary;
  std::vector<Triangle> remainder, strip;
  StripRegion region() const { return {cyl.vertices, boundary, remainder}; }
};

Band band(const std::vector<uint32_t>& counts) {
  Band b;
  b.cyl = cylinder(counts);
  std::vector<Triangle> reused = b.cyl.bands[0];
  reused.insert(reused.end(), b.cyl.bands[1].begin(), b.cyl.bands[1].end());
  b.boundary = FillIndex::of(reused, b.cyl.first[3]).boundary;
  b.strip = b.cyl.bands[2];
  for (size_t j = 3; j < b.cyl.bands.size(); ++j)
    b.remainder.insert(b.remainder.end(), b.cyl.bands[j].begin(), b.cyl.bands[j].end());
  return b;
}

Triangle least_first(Triangle t) {
  while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
  return t;
}

std::vector<Triangle> canonical(std::vector<Triangle> ts) {
  for (Triangle& t : ts) t = least_first(t);
  std::sort(ts.begin(), ts.end());
  return ts;
}

TEST(SeamStrip, ZipperBandRoundTripsInAFewBitsATriangle) {
  // A regular band (48 vertices on both rings) and one between rings of 48 and 31 vertices.
  for (uint32_t top : {48u, 31u}) {
    const Band b = band({48, 48, 48, top, top, top});
    auto coded = encode_strip(b.region(), b.strip);
    ASSERT_TRUE(coded.ok()) << coded.status().to_string();
    EXPECT_EQ(canonical(coded->triangles), canonical(b.strip));
    auto decoded = decode_strip(b.region(), uint32_t(b.strip.size()), coded->bytes);
    ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
    EXPECT_EQ(*decoded, coded->triangles);
    // Explicit indices would take 3 x 9 bits a triangle; the zipper takes a few.
    EXPECT_LT(8.0 * double(coded->bytes.size()) / double(b.strip.size()), 3.0)
        << coded->bytes.size() << " bytes for " << b.strip.size() << " triangles";
  }
}

TEST(SeamStrip, TrianglesAwayFromTheBandAreCodedExplicitly) {
  const Band b = band({24, 24, 24, 24, 24});
  // Every third strip triangle only: none shares an edge with the one before it.
  std::vector<Triangle> scattered;
  for (size_t k = 0; k < b.strip.size(); k += 3) scattered.push_back(b.strip[k]);
  // A triangle of three remainder vertices, and one of three reused vertices.
  scattered.push_back({b.cyl.first[4], b.cyl.first[4] + 2, b.cyl.first[4] + 1});
  scattered.push_back({0, 5, 3});
  auto coded = encode_strip(b.region(), scattered);
  ASSERT_TRUE(coded.ok()) << coded.status().to_string();
  EXPECT_EQ(canonical(coded->triangles), canonical(scattered));
  auto decoded = decode_strip(b.region(), uint32_t(scattered.size()), coded->bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(*decoded, coded->triangles);
}

TEST(SeamStrip, EncoderRefusesInvalidTriangles) {
  const Band b = band({12, 12, 12, 12, 12});
  const std::vector<Triangle> out_of_range{{0, 1, b.cyl.vertices}};
  EXPECT_EQ(encode_strip(b.region(), out_of_range).status().code(), StatusCode::kInvalidArgument);
  const std::vector<Triangle> repeated{{0, 1, 1}};
  EXPECT_EQ(encode_strip(b.region(), repeated).status().code(), StatusCode::kInvalidArgument);
  auto none = encode_strip(b.region(), {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->bytes.empty());
}

// Damaged bytes never crash the decoder: every truncation and every flipped bit decodes to
// valid triangles or fails with kCorruptStream; asking for more triangles than were coded
// reads past the end.
TEST(SeamStrip, DamagedBytesFailCleanly) {
  const Band b = band({32, 32, 32, 27, 27, 27});
  auto coded = encode_strip(b.region(), b.strip);
  ASSERT_TRUE(coded.ok());
  const uint32_t count = uint32_t(b.strip.size());
  auto expect_clean = [&](const std::vector<uint8_t>& bytes, uint32_t n) {
    auto d = decode_strip(b.region(), n, bytes);
    if (d.ok()) {
      EXPECT_EQ(d->size(), n);
      for (const Triangle& t : *d)
        for (uint32_t v : t) EXPECT_LT(v, b.cyl.vertices);
    } else {
      EXPECT_EQ(d.status().code(), StatusCode::kCorruptStream) << d.status().to_string();
    }
    return d.ok();
  };
  EXPECT_FALSE(expect_clean(coded->bytes, count + 1));
  for (size_t n = 0; n < coded->bytes.size(); ++n)
    EXPECT_FALSE(
        expect_clean({coded->bytes.begin(), coded->bytes.begin() + std::ptrdiff_t(n)}, count))
        << "truncated to " << n << " bytes";
  for (size_t i = 0; i < coded->bytes.size() * 8; ++i) {
    std::vector<uint8_t> flipped = coded->bytes;
    flipped[i / 8] = uint8_t(flipped[i / 8] ^ (1u << (i % 8)));
    expect_clean(flipped, count);
  }
  EXPECT_EQ(decode_strip(b.region(), 0, coded->bytes).status().code(), StatusCode::kCorruptStream);
}

// The open-edge scans are bounded: a fan of strip triangles around a vertex that already has
// 20,000 open edges scans them for every triangle, and stops with kLimitExceeded. Encoder and
// decoder share the scan, so a hostile stream meets the same bound.
TEST(SeamStrip, ScansStopAtTheWorkBound) {
  const uint32_t fan = 20000, strip_count = 1000;
  std::vector<Triangle> remainder;
  for (uint32_t k = 0; k < fan; ++k) remainder.push_back({0, 1 + 2 * k, 2 + 2 * k});
  const uint32_t apex = 1 + 2 * fan;
  std::vector<Triangle> strip;
  for (uint32_t k = 0; k < strip_count; ++k) strip.push_back({0, apex + k, apex + k + 1});
  const StripRegion region{apex + strip_count + 1, {}, remainder};
  EXPECT_EQ(encode_strip(region, strip).status().code(), StatusCode::kLimitExceeded);
  // A small fan stays well within it.
  const std::vector<Triangle> few(remainder.begin(), remainder.begin() + 50);
  const StripRegion small{apex + strip_count + 1, {}, few};
  auto coded = encode_strip(small, strip);
  ASSERT_TRUE(coded.ok()) << coded.status().to_string();
  auto decoded = decode_strip(small, strip_count, coded->bytes);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(canonical(*decoded), canonical(strip));
}

}  // namespace
}  // namespace mc
