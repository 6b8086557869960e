// Predicted-frame payload (formats 1.1 to 1.8): syntax round trip with both residual codings
// (zstd varints, range-coded), the decoding process (reused vertices moved and offset,
// remainder welded, persistent ids), remainders welded by position (format 1.3: the weld rule,
// the encoder's fallback to the weld attribute, the work cap), labels coded by their neighbours
// (format 1.6), labels by a flood from seeds (format 1.7), splits of reused triangles (format
// 1.8), the Flags byte against the stream's
// minor version, frozen 1.2 payload bytes, and untrusted input.
#include "codec/predicted_frame.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "codec/keyframe_codec.h"
#include "format/bytes.h"
#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

constexpr int kQp = 11;

// A reference sphere; the first half of its triangles reused by two patches (one shifted by
// a translation with normal residuals, one fixed with vector residuals), the other half coded
// as the remainder with its shared vertices welded.
struct Fixture {
  DecodedFrame reference;
  PredictedFrame frame;
};

// The remainder: the triangles no label reuses, their reused corners welded (at their
// reference positions, or at their decoded positions in `reused` when given).
Mesh fixture_remainder(const Mesh& ref, std::span<const uint32_t> labels, const Mesh* reused,
                       std::vector<uint32_t>& weld) {
  const ReuseLayout layout = reuse_layout(ref, labels);
  Mesh rem;
  weld.clear();
  std::vector<uint32_t> index(ref.vertex_count(), UINT32_MAX);
  for (size_t t = 0; t < ref.triangle_count(); ++t) {
    if (labels[t] != 0) continue;
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = ref.triangles[t][size_t(k)];
      if (index[v] == UINT32_MAX) {
        index[v] = uint32_t(rem.positions.size());
        const uint32_t slot = layout.slot[v];
        rem.positions.push_back(reused && slot != UINT32_MAX ? reused->positions[slot]
                                                             : ref.positions[v]);
        weld.push_back(slot == UINT32_MAX ? 0 : slot + 1);
      }
      tri[size_t(k)] = index[v];
    }
    rem.triangles.push_back(tri);
  }
  return rem;
}

Fixture make_fixture() {
  Fixture f;
  f.reference = keyframe_state(test::uv_sphere(1.0f, 12, 16));
  const Mesh& ref = f.reference.mesh;
  const size_t n = ref.triangle_count();
  f.frame.labels.assign(n, 0);
  for (size_t t = 0; t < n / 2; ++t) f.frame.labels[t] = t < n / 4 ? 1 : 2;
  const double step = residual_step(ref, kQp);
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  f.frame.patches.push_back(*quantize_motion(identity, {0.01, 0, 0}, step, ResidualMode::kNormal));
  f.frame.patches.push_back(*quantize_motion(identity, {0, 0, 0}, step, ResidualMode::kVector));
  const ReuseLayout layout = reuse_layout(ref, f.frame.labels);
  for (size_t i = 0; i < layout.vertices.size(); ++i) {
    const int count = residual_count(f.frame.patches[layout.owner[i]].mode);
    for (int c = 0; c < count; ++c) f.frame.residuals.push_back(int32_t(i % 7) - 3 + c);
  }
  std::vector<uint32_t> weld;
  const Mesh rem = fixture_remainder(ref, f.frame.labels, nullptr, weld);
  f.frame.remainder = *encode_labelled_mesh(rem, weld, {kQp, 7});
  return f;
}

constexpr ResidualCoding kCodings[] = {ResidualCoding::kZstdVarints, ResidualCoding::kRange};

const char* name(ResidualCoding coding) {
  return coding == ResidualCoding::kRange ? "range" : "zstd";
}

// The stream minor version a payload of `coding` needs.
uint16_t minor_of(ResidualCoding coding) { return coding == ResidualCoding::kRange ? 2 : 1; }

// Serializes with `coding`, parses in a stream of the minor it needs; the residuals that come
// back.
std::vector<int32_t> round_trip(const PredictedFrame& frame, const Mesh& reference,
                                ResidualCoding coding) {
  auto bytes = serialize_predicted_frame(frame, reference, coding);
  EXPECT_TRUE(bytes.ok()) << bytes.status().to_string();
  if (!bytes.ok()) return {};
  EXPECT_EQ(predicted_payload_minor(*bytes), minor_of(coding));
  auto parsed = parse_predicted_frame(*bytes, reference, 1u << 20, minor_of(coding));
  EXPECT_TRUE(parsed.ok()) << name(coding) << ": " << parsed.status().to_string();
  if (!parsed.ok()) return {};
  return parsed->residuals;
}

// Payloads `a` and `b` (in streams of minor `minor_a`, `minor_b`) decode to the same mesh.
void expect_same_frame(const std::vector<uint8_t>& a, uint16_t minor_a,
                       const std::vector<uint8_t>& b, uint16_t minor_b,
                       const DecodedFrame& reference) {
  auto da = decode_predicted_frame(a, reference, kQp, 1u << 20, minor_a);
  auto db = decode_predicted_frame(b, reference, kQp, 1u << 20, minor_b);
  ASSERT_TRUE(da.ok()) << da.status().to_string();
  ASSERT_TRUE(db.ok()) << db.status().to_string();
  EXPECT_EQ(da->mesh.positions, db->mesh.positions);
  EXPECT_EQ(da->mesh.triangles, db->mesh.triangles);
}

TEST(PredictedFrame, SyntaxRoundTrip) {
  const Fixture f = make_fixture();
  auto bytes = serialize_predicted_frame(f.frame, f.reference.mesh);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  EXPECT_EQ((*bytes)[0], 1);  // the default coding is format 1.2's range coding
  auto parsed = parse_predicted_frame(*bytes, f.reference.mesh, 1u << 20);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->labels, f.frame.labels);
  EXPECT_EQ(parsed->residuals, f.frame.residuals);
  EXPECT_EQ(parsed->remainder, f.frame.remainder);
  ASSERT_EQ(parsed->patches.size(), f.frame.patches.size());
  for (size_t k = 0; k < f.frame.patches.size(); ++k) {
    EXPECT_EQ(parsed->patches[k].rotation, f.frame.patches[k].rotation);
    EXPECT_EQ(parsed->patches[k].translation, f.frame.patches[k].translation);
    EXPECT_EQ(parsed->patches[k].mode, f.frame.patches[k].mode);
  }
}

TEST(PredictedFrame, BothCodingsRoundTripTheSameFrame) {
  const Fixture f = make_fixture();
  for (ResidualCoding coding : kCodings)
    EXPECT_EQ(round_trip(f.frame, f.reference.mesh, coding), f.frame.residuals) << name(coding);
  // The same frame decodes to the same mesh whichever coding carried it.
  auto range = serialize_predicted_frame(f.frame, f.reference.mesh, ResidualCoding::kRange);
  auto zstd = serialize_predicted_frame(f.frame, f.reference.mesh, ResidualCoding::kZstdVarints);
  auto a = decode_predicted_frame(*range, f.reference, kQp, 1u << 20, 2);
  auto b = decode_predicted_frame(*zstd, f.reference, kQp, 1u << 20, 1);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->mesh.positions, b->mesh.positions);
  EXPECT_EQ(a->mesh.triangles, b->mesh.triangles);
}

// Residuals the prediction gets exactly (every delta 0), a constant offset, random values over
// the whole int32 range, and the extremes alternating (deltas of +-(2^32 - 1)), in normal and
// vector mode.
TEST(PredictedFrame, ResidualsRoundTripOverTheWholeInt32Range) {
  Fixture f = make_fixture();
  const size_t n = f.frame.residuals.size();
  std::mt19937 rng(5);
  std::vector<std::vector<int32_t>> cases(6, std::vector<int32_t>(n));
  for (size_t i = 0; i < n; ++i) {
    cases[0][i] = 0;
    cases[1][i] = 17;
    cases[2][i] = int32_t(rng());
    cases[3][i] = i % 2 ? INT32_MAX : INT32_MIN;
    cases[4][i] = (i / 3) % 2 ? INT32_MAX : INT32_MIN;
    cases[5][i] = int32_t(rng() % 9) - 4 + (i % 50 == 0 ? int32_t(rng() % 100000) : 0);
  }
  for (size_t k = 0; k < cases.size(); ++k) {
    f.frame.residuals = cases[k];
    for (ResidualCoding coding : kCodings)
      EXPECT_EQ(round_trip(f.frame, f.reference.mesh, coding), cases[k])
          << "case " << k << ", " << name(coding);
  }
}

// Delta 0 is the cheapest symbol: residuals the prediction gets exactly (all 0) cost a few
// bytes for the whole frame (the model learns the zero flag), far less than small or large
// random residuals.
TEST(PredictedFrame, ZeroDeltasCostAlmostNothing) {
  Fixture f = make_fixture();
  f.frame.remainder.clear();
  const size_t n = f.frame.residuals.size();
  ASSERT_GT(n, 150u);
  std::mt19937 rng(3);
  auto size_with = [&](int32_t spread) {
    for (int32_t& r : f.frame.residuals)
      r = spread == 0 ? 0 : int32_t(rng() % uint32_t(2 * spread + 1)) - spread;
    return serialize_predicted_frame(f.frame, f.reference.mesh)->size();
  };
  const size_t zero = size_with(0), small = size_with(2), large = size_with(1000);
  EXPECT_LT(zero, small);
  EXPECT_LT(small, large);
  PredictedFrame none = f.frame;  // no residuals at all: an empty section
  for (PatchMotion& p : none.patches) p.mode = ResidualMode::kNone;
  none.residuals.clear();
  const size_t empty = serialize_predicted_frame(none, f.reference.mesh)->size();
  EXPECT_LE(zero, empty + 16) << n << " zero deltas";
  EXPECT_TRUE(round_trip(none, f.reference.mesh, ResidualCoding::kRange).empty());
}

// Labels of patches over a sphere whose triangles are in a scrambled order (short runs) are coded
// by their neighbours (format 1.6, Flags bit 4), which saves more than a byte per 32 triangles, and
// decode to the same frame as the runs of a 1.1 payload; a 1.5 stream cannot hold them.
TEST(PredictedFrame, LabelsCodedByNeighboursWhereTheySaveEnough) {
  Fixture f = make_fixture();
  {  // The sphere's triangles in a scrambled order: every run is short.
    Mesh shuffled = f.reference.mesh;
    std::mt19937 rng(11);
    std::shuffle(shuffled.triangles.begin(), shuffled.triangles.end(), rng);
    f.reference = keyframe_state(std::move(shuffled));
  }
  const Mesh& ref = f.reference.mesh;
  const size_t n = ref.triangle_count();
  for (size_t t = 0; t < n; ++t) {
    // Four patches in sectors of the sphere and a band not reused: many runs per ring.
    const Triangle& tri = ref.triangles[t];
    const Vec3f& p = ref.positions[tri[0]];
    const double angle = std::atan2(double(p[1]), double(p[0]));
    f.frame.labels[t] = p[2] > 0.5f ? 0 : 1 + uint32_t(std::lround((angle + M_PI) / M_PI * 2)) % 4;
  }
  f.frame.patches.assign(4, f.frame.patches[0]);
  f.frame.residuals.clear();
  const ReuseLayout layout = reuse_layout(ref, f.frame.labels);
  for (size_t i = 0; i < layout.vertices.size(); ++i) f.frame.residuals.push_back(int32_t(i % 5));
  std::vector<uint32_t> weld;
  const Mesh rem = fixture_remainder(ref, f.frame.labels, nullptr, weld);
  f.frame.remainder = *encode_labelled_mesh(rem, weld, {kQp, 7});
  auto runs = serialize_predicted_frame(f.frame, ref, ResidualCoding::kZstdVarints);
  auto coded = serialize_predicted_frame(f.frame, ref);
  ASSERT_TRUE(runs.ok()) << runs.status().to_string();
  ASSERT_TRUE(coded.ok()) << coded.status().to_string();
  EXPECT_EQ((*coded)[0] & 0x10, 0x10);
  EXPECT_EQ(predicted_payload_minor(*coded), kMinorContextLabels);
  auto parsed = parse_predicted_frame(*coded, ref, 1u << 20, kMinorContextLabels);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->labels, f.frame.labels);
  EXPECT_EQ(parsed->residuals, f.frame.residuals);
  EXPECT_EQ(parsed->remainder, f.frame.remainder);
  expect_same_frame(*coded, kMinorContextLabels, *runs, 1, f.reference);
  auto old = parse_predicted_frame(*coded, ref, 1u << 20, kMinorCodedStrip);
  EXPECT_EQ(old.status().code(), StatusCode::kCorruptStream) << old.status().to_string();
  // The plain fixture's labels are three runs, smaller than their neighbour coding: format 1.2.
  const Fixture plain = make_fixture();
  EXPECT_EQ(predicted_payload_minor(*serialize_predicted_frame(plain.frame, plain.reference.mesh)),
            kMinorRangeCodedResiduals);
}

// A sphere (its triangles in a scrambled order) whose triangles away from its top and from its
// equator are reused (two pieces) by patches whose labels are those of a flood from a seed each
// (codec/region_flood.h).
Fixture flood_fixture() {
  Fixture f;
  Mesh sphere = test::uv_sphere(1.0f, 30, 40);
  std::mt19937 rng(3);
  std::shuffle(sphere.triangles.begin(), sphere.triangles.end(), rng);
  f.reference = keyframe_state(std::move(sphere));
  const Mesh& ref = f.reference.mesh;
  std::vector<uint32_t> reused(ref.triangle_count());
  for (size_t t = 0; t < ref.triangle_count(); ++t) {
    const float z = ref.positions[ref.triangles[t][0]][2];
    reused[t] = z < 0.8f && std::abs(z) > 0.15f;
  }
  const uint32_t n = uint32_t(ref.triangle_count());
  for (uint32_t from = 0; from < n; from += 300) {
    uint32_t t = from;
    while (t < n && !reused[t]) ++t;
    if (t < n && (f.frame.seeds.empty() || f.frame.seeds.back().triangle < t))
      f.frame.seeds.push_back({t, uint32_t(f.frame.seeds.size() + 1)});
  }
  size_t unreached = 1;
  f.frame.labels =
      flood_labels(ref.triangles, ref.vertex_count(), reused, f.frame.seeds, &unreached);
  EXPECT_EQ(unreached, 0u);
  const double step = residual_step(ref, kQp);
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  f.frame.patches.assign(f.frame.seeds.size(),
                         *quantize_motion(identity, {0.001, 0, 0}, step, ResidualMode::kNormal));
  const ReuseLayout layout = reuse_layout(ref, f.frame.labels);
  for (size_t i = 0; i < layout.vertices.size(); ++i) f.frame.residuals.push_back(int32_t(i % 3));
  std::vector<uint32_t> weld;
  const Mesh rem = fixture_remainder(ref, f.frame.labels, nullptr, weld);
  f.frame.remainder = *encode_labelled_mesh(rem, weld, {kQp, 7});
  return f;
}

// `payload` (labels by a flood) with its seeds replaced by `seeds`, the reuse mask kept.
std::vector<uint8_t> with_seeds(const std::vector<uint8_t>& payload, size_t patches,
                                std::span<const RegionSeed> seeds) {
  fmt::ByteReader r(payload);
  EXPECT_TRUE(r.read_u8().ok() && r.read_varint().ok());
  for (size_t p = 0; p < patches; ++p) {
    EXPECT_TRUE(r.read_u8().ok());
    for (int k = 0; k < 6; ++k) EXPECT_TRUE(r.read_svarint().ok());
  }
  const size_t field_at = r.position();
  const uint64_t size = *r.read_varint();
  const size_t end = r.position() + size_t(size);
  const uint64_t count = *r.read_varint();
  for (uint64_t i = 0; i < 2 * count; ++i) EXPECT_TRUE(r.read_varint().ok());
  fmt::ByteWriter field;
  field.put_varint(seeds.size());
  int64_t last = 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    field.put_varint(i == 0 ? seeds[i].triangle : seeds[i].triangle - seeds[i - 1].triangle - 1);
    field.put_svarint(int64_t(seeds[i].label) - (last + 1));
    last = seeds[i].label;
  }
  field.put_bytes(std::span<const uint8_t>(payload).subspan(r.position(), end - r.position()));
  fmt::ByteWriter w;
  w.put_bytes(std::span<const uint8_t>(payload).first(field_at));
  w.put_varint(field.bytes().size());
  w.put_bytes(field.bytes());
  w.put_bytes(std::span<const uint8_t>(payload).subspan(end));
  return w.take();
}

// Format 1.7: labels that a flood from the frame's seeds gives back are coded as the seeds
// and which triangles are reused (Flags bit 5), smaller than the neighbour coding of the same
// labels; they parse back to the same labels and seeds and decode to the same frame. Seeds
// that do not give back the labels are not used. Bit 5 is corrupt in a 1.6 stream and with
// bit 4; a seed on a triangle that is not reused, a seed's label beyond the patches and a
// reused piece that no seed reaches are corrupt; truncated or flipped payloads fail cleanly.
TEST(PredictedFrame, LabelsByAFloodWhereTheSeedsGiveThemBack) {
  const Fixture f = flood_fixture();
  const Mesh& ref = f.reference.mesh;
  ASSERT_GE(f.frame.seeds.size(), 4u);
  PredictedFrame unseeded = f.frame;
  unseeded.seeds.clear();
  auto flood = serialize_predicted_frame(f.frame, ref);
  auto neighbours = serialize_predicted_frame(unseeded, ref);
  ASSERT_TRUE(flood.ok()) << flood.status().to_string();
  ASSERT_TRUE(neighbours.ok()) << neighbours.status().to_string();
  EXPECT_EQ((*flood)[0] & 0x30, 0x20);
  EXPECT_EQ((*neighbours)[0] & 0x30, 0x10);
  EXPECT_LT(flood->size() + 50, neighbours->size());
  EXPECT_EQ(predicted_payload_minor(*flood), kMinorFloodLabels);
  auto parsed = parse_predicted_frame(*flood, ref, 1u << 20, kMinorFloodLabels);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->labels, f.frame.labels);
  EXPECT_EQ(parsed->seeds, f.frame.seeds);
  EXPECT_EQ(parsed->residuals, f.frame.residuals);
  expect_same_frame(*flood, kMinorFloodLabels, *neighbours, kMinorFloodLabels, f.reference);

  PredictedFrame moved = f.frame;  // one triangle to another patch: the flood cannot say so
  const auto it = std::find(moved.labels.begin(), moved.labels.end(), 2u);
  ASSERT_NE(it, moved.labels.end());
  *it = 3;
  EXPECT_EQ((*serialize_predicted_frame(moved, ref))[0] & 0x20, 0);

  auto old = parse_predicted_frame(*flood, ref, 1u << 20, kMinorContextLabels);
  EXPECT_EQ(old.status().code(), StatusCode::kCorruptStream) << old.status().to_string();
  EXPECT_EQ(check_payload_flags((*flood)[0], kMinorFloodLabels, kMinorContextLabels).code(),
            StatusCode::kUnsupportedVersion);
  std::vector<uint8_t> both = *flood;
  both[0] |= 0x10;
  EXPECT_EQ(parse_predicted_frame(both, ref, 1u << 20).status().code(), StatusCode::kCorruptStream);

  const size_t patches = f.frame.patches.size();
  EXPECT_EQ(with_seeds(*flood, patches, f.frame.seeds), *flood);  // the helper rewrites alike
  std::vector<RegionSeed> seeds = f.frame.seeds;
  const auto idle = std::find(f.frame.labels.begin(), f.frame.labels.end(), 0u);
  ASSERT_NE(idle, f.frame.labels.end());
  seeds[0].triangle = uint32_t(idle - f.frame.labels.begin());
  std::sort(seeds.begin(), seeds.end(),
            [](const RegionSeed& x, const RegionSeed& y) { return x.triangle < y.triangle; });
  std::vector<std::vector<uint8_t>> corrupt{with_seeds(*flood, patches, seeds)};
  seeds = f.frame.seeds;
  seeds.back().label = uint32_t(patches + 1);
  corrupt.push_back(with_seeds(*flood, patches, seeds));
  seeds.clear();  // only the seeds above the equator: the piece below it is not reached
  for (const RegionSeed& s : f.frame.seeds)
    if (ref.positions[ref.triangles[s.triangle][0]][2] > 0) seeds.push_back(s);
  ASSERT_LT(seeds.size(), f.frame.seeds.size());
  ASSERT_FALSE(seeds.empty());
  corrupt.push_back(with_seeds(*flood, patches, seeds));
  for (const std::vector<uint8_t>& bad : corrupt) {
    auto p = parse_predicted_frame(bad, ref, 1u << 20);
    EXPECT_EQ(p.status().code(), StatusCode::kCorruptStream) << p.status().to_string();
  }
  for (size_t n = 0; n < flood->size(); ++n) {
    auto cut = decode_predicted_frame(std::span<const uint8_t>(*flood).first(n), f.reference, kQp,
                                      1u << 20, kMinorFloodLabels);
    EXPECT_FALSE(cut.ok()) << "prefix " << n;
  }
  for (size_t i = 0; i < flood->size(); ++i) {
    std::vector<uint8_t> bad = *flood;
    bad[i] ^= 0x5a;
    auto decoded = decode_predicted_frame(bad, f.reference, kQp, 1u << 20, kMinorFloodLabels);
    if (!decoded.ok()) {
      const StatusCode code = decoded.status().code();
      EXPECT_TRUE(code == StatusCode::kCorruptStream || code == StatusCode::kLimitExceeded)
          << "byte " << i << ": " << decoded.status().to_string();
    }
  }
}

// Flags: bit 0 (range-coded residuals) is valid from format 1.2 on, bit 1 (position welds)
// from 1.3 on, bit 2 (derived fill) from 1.4 on, bit 3 (coded strip) from 1.5 on, bit 4
// (labels coded by their neighbours) from 1.6 on, bit 5 (labels by a flood) from 1.7 on; bits
// 6-7 are reserved (corrupt) unless the stream is newer than this decoder (unsupported
// version).
TEST(PredictedFrame, FlagsFollowTheStreamMinorVersion) {
  const Fixture f = make_fixture();
  const Mesh& ref = f.reference.mesh;
  const std::vector<uint8_t> range = *serialize_predicted_frame(f.frame, ref);
  const std::vector<uint8_t> zstd =
      *serialize_predicted_frame(f.frame, ref, ResidualCoding::kZstdVarints);
  EXPECT_EQ(zstd[0], 0);
  EXPECT_EQ(range[0], 1);
  EXPECT_TRUE(parse_predicted_frame(zstd, ref, 1u << 20, 1).ok());  // 1.1 payloads decode
  EXPECT_TRUE(parse_predicted_frame(zstd, ref, 1u << 20, 2).ok());  // also inside 1.2 streams
  EXPECT_TRUE(parse_predicted_frame(range, ref, 1u << 20, 2).ok());
  EXPECT_TRUE(parse_predicted_frame(range, ref, 1u << 20, 7).ok());  // newer minors read it
  for (int minor : {0, 1}) {
    auto old = parse_predicted_frame(range, ref, 1u << 20, uint16_t(minor));
    EXPECT_EQ(old.status().code(), StatusCode::kCorruptStream) << old.status().to_string();
  }
  for (int bit = 1; bit < 8; ++bit) {
    for (const std::vector<uint8_t>& good : {range, zstd}) {
      std::vector<uint8_t> bad = good;
      bad[0] = uint8_t(bad[0] | (1u << bit));
      for (int minor : {1, 2}) {  // bit 1 too: position welds need 1.3
        auto r = parse_predicted_frame(bad, ref, 1u << 20, uint16_t(minor));
        EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream)
            << "bit " << bit << ", minor " << minor << ": " << r.status().to_string();
        auto d = decode_predicted_frame(bad, f.reference, kQp, 1u << 20, uint16_t(minor));
        EXPECT_EQ(d.status().code(), StatusCode::kCorruptStream);
      }
      if (bit >= 1 && bit <= 6)
        continue;  // known to this decoder (bits 1, 3, 4, 5 and 6 bring or change a field that
                   // then misreads: corrupt; bit 2 is a derived fill)
      auto newer = parse_predicted_frame(bad, ref, 1u << 20, uint16_t(fmt::kFormatMinor + 1));
      EXPECT_EQ(newer.status().code(), StatusCode::kUnsupportedVersion)
          << newer.status().to_string();
    }
  }
  // A flipped flag bit 0 is caught too: each payload then reads the other coding's section.
  std::vector<uint8_t> as_zstd = range, as_range = zstd;
  as_zstd[0] = 0;
  as_range[0] = 1;
  EXPECT_EQ(parse_predicted_frame(as_zstd, ref, 1u << 20, 2).status().code(),
            StatusCode::kCorruptStream);
  EXPECT_EQ(parse_predicted_frame(as_range, ref, 1u << 20, 2).status().code(),
            StatusCode::kCorruptStream);
}

// Where the residual section of a payload lies (the codec's own locator).
using SectionSpan = ResidualSectionSpan;
SectionSpan residual_section(const std::vector<uint8_t>& payload) {
  auto s = locate_residual_section(payload);
  EXPECT_TRUE(s.ok()) << s.status().to_string();
  return s.ok() ? *s : SectionSpan{};
}

// `payload` with its residual section's bytes replaced by `section`.
std::vector<uint8_t> with_residual_section(const std::vector<uint8_t>& payload,
                                           std::span<const uint8_t> section) {
  const SectionSpan at = residual_section(payload);
  fmt::ByteWriter w;
  w.put_bytes(std::span<const uint8_t>(payload).first(at.start));
  w.put_varint(section.size());
  w.put_bytes(section);
  w.put_bytes(std::span<const uint8_t>(payload).subspan(at.end));
  return w.take();
}

// Format 1.2 payload bytes that must decode forever (and that the writer reproduces): a
// reference with every triangle reused by a normal-mode and a vector-mode patch, no remainder
// (so no Draco bytes). See golden_payload_v1_2.inc.
const std::vector<uint8_t> kGoldenPayloadV1_2 = {
#include "golden_payload_v1_2.inc"
};

PredictedFrame golden_frame(const Mesh& ref) {
  PredictedFrame frame;
  const size_t n = ref.triangle_count();
  frame.labels.assign(n, 1);
  for (size_t t = n / 3; t < n; ++t) frame.labels[t] = 2;
  const double step = residual_step(ref, kQp);
  const double c = std::cos(0.01), s = std::sin(0.01);
  frame.patches.push_back(*quantize_motion({c, -s, 0, s, c, 0, 0, 0, 1}, {0.02, 0, -0.01}, step,
                                           ResidualMode::kNormal));
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  frame.patches.push_back(*quantize_motion(identity, {0, 0.005, 0}, step, ResidualMode::kVector));
  const ReuseLayout layout = reuse_layout(ref, frame.labels);
  for (size_t i = 0; i < layout.vertices.size(); ++i) {
    const int count = residual_count(frame.patches[layout.owner[i]].mode);
    for (int k = 0; k < count; ++k) {
      const size_t x = frame.residuals.size();
      // Mostly small, some zero runs, one escape and the int32 extremes.
      int32_t v = int32_t((x * 7 + 3) % 5) - 2 + (x % 11 == 0 ? 9 : 0);
      if (x % 13 < 3) v = 0;
      if (x == 40) v = 123456;
      if (x == 41) v = INT32_MIN;
      if (x == 42) v = INT32_MAX;
      frame.residuals.push_back(v);
    }
  }
  return frame;
}

TEST(PredictedFrame, GoldenV1_2PayloadDecodesAndIsReproduced) {
  const DecodedFrame reference = keyframe_state(test::uv_sphere(1.0f, 6, 8));
  const PredictedFrame frame = golden_frame(reference.mesh);
  // The 1.2 form of the labels.
  auto bytes =
      serialize_predicted_frame(frame, reference.mesh, ResidualCoding::kRange, LabelCoding::kRuns);
  ASSERT_TRUE(bytes.ok());
  if (std::getenv("MC_PRINT_GOLDEN_PAYLOAD")) {  // to write golden_payload_v1_2.inc, once
    for (size_t i = 0; i < bytes->size(); ++i)
      std::printf("0x%02X,%s", (*bytes)[i], i % 12 == 11 ? "\n" : " ");
    std::printf("\n");
  }
  auto parsed = parse_predicted_frame(kGoldenPayloadV1_2, reference.mesh, 1u << 20, 2);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->labels, frame.labels);
  EXPECT_EQ(parsed->residuals, frame.residuals);
  EXPECT_TRUE(parsed->remainder.empty());
  EXPECT_TRUE(decode_predicted_frame(kGoldenPayloadV1_2, reference, kQp, 1u << 20, 2).ok());
  // The writer reproduces every byte it owns; the labels are a zstd frame, whose bytes another
  // zstd version may choose differently, so they are compared decoded (above).
  ASSERT_EQ(kGoldenPayloadV1_2.size(), 168u);
  const SectionSpan want = residual_section(kGoldenPayloadV1_2), got = residual_section(*bytes);
  EXPECT_EQ(std::vector<uint8_t>(kGoldenPayloadV1_2.begin(), kGoldenPayloadV1_2.begin() + 21),
            std::vector<uint8_t>(bytes->begin(), bytes->begin() + 21));  // flags, patches
  EXPECT_EQ(std::vector<uint8_t>(kGoldenPayloadV1_2.begin() + std::ptrdiff_t(want.begin),
                                 kGoldenPayloadV1_2.end()),
            std::vector<uint8_t>(bytes->begin() + std::ptrdiff_t(got.begin), bytes->end()));
}

TEST(PredictedFrame, ReconstructionMovesReusedVerticesAndWeldsTheRemainder) {
  const Fixture f = make_fixture();
  auto decoded = reconstruct_predicted(f.reference, f.frame, kQp, 1u << 20);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  const Mesh& ref = f.reference.mesh;
  const ReuseLayout layout = reuse_layout(ref, f.frame.labels);
  const double step = residual_step(ref, kQp);
  const auto normals = reference_normals(ref);
  // Reused vertices first, in canonical order, moved as the syntax says.
  size_t at = 0;
  for (size_t i = 0; i < layout.vertices.size(); ++i) {
    const uint32_t v = layout.vertices[i];
    const RigidMotion m = dequantize_motion(f.frame.patches[layout.owner[i]], step);
    auto p = m.apply({ref.positions[v][0], ref.positions[v][1], ref.positions[v][2]});
    if (f.frame.patches[layout.owner[i]].mode == ResidualMode::kNormal) {
      const auto n = m.rotate(normals[v]);
      for (int a = 0; a < 3; ++a) p[size_t(a)] += f.frame.residuals[at] * step * n[size_t(a)];
      ++at;
    } else {
      for (int a = 0; a < 3; ++a) p[size_t(a)] += f.frame.residuals[at++] * step;
    }
    for (int a = 0; a < 3; ++a)
      EXPECT_EQ(decoded->mesh.positions[i][size_t(a)], float(p[size_t(a)])) << "vertex " << i;
    EXPECT_EQ(decoded->vertex_ids[i], f.reference.vertex_ids[v]);
    EXPECT_EQ(decoded->source_vertex[i], v);
  }
  // Welded: the result is as closed as the reference (every edge in exactly two triangles).
  EXPECT_EQ(decoded->mesh.triangle_count(), ref.triangle_count());
  EXPECT_TRUE(test::every_edge_twice(decoded->mesh));
  // New vertices get fresh ids after the reference's.
  for (size_t i = layout.vertices.size(); i < decoded->mesh.vertex_count(); ++i) {
    EXPECT_GE(decoded->vertex_ids[i], f.reference.next_id);
    EXPECT_EQ(decoded->source_vertex[i], DecodedFrame::kNoSource);
  }
  EXPECT_EQ(decoded->next_id,
            f.reference.next_id + (decoded->mesh.vertex_count() - layout.vertices.size()));
}

TEST(PredictedFrame, MotionQuantizationIsFine) {
  const double angle = 0.3, c = std::cos(angle), s = std::sin(angle);
  const std::array<double, 9> rot{c, -s, 0, s, c, 0, 0, 0, 1};
  auto q = quantize_motion(rot, {0.5, -0.25, 2.0}, 1e-3, ResidualMode::kNone);
  ASSERT_TRUE(q.ok());
  const RigidMotion m = dequantize_motion(*q, 1e-3);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(m.rotation[size_t(i)], rot[size_t(i)], 4e-6);
  EXPECT_NEAR(m.translation[0], 0.5, 1e-3 / 64);
  EXPECT_NEAR(m.translation[2], 2.0, 1e-3 / 64);
}

// Each prefix in its own allocation, so the address sanitizer sees any over-read.
TEST(PredictedFrame, EveryTruncatedPayloadFailsCleanly) {
  const Fixture f = make_fixture();
  for (ResidualCoding coding : kCodings) {
    const std::vector<uint8_t> bytes =
        *serialize_predicted_frame(f.frame, f.reference.mesh, coding);
    for (size_t n = 0; n < bytes.size(); ++n) {
      std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
      std::copy(bytes.begin(), bytes.begin() + std::ptrdiff_t(n), block.get());
      auto decoded = decode_predicted_frame(std::span<const uint8_t>(block.get(), n), f.reference,
                                            kQp, 1u << 20, minor_of(coding));
      EXPECT_FALSE(decoded.ok()) << name(coding) << " prefix " << n;
    }
  }
}

TEST(PredictedFrame, FlippedBytesFailOrDecode) {
  const Fixture f = make_fixture();
  for (ResidualCoding coding : kCodings) {
    const std::vector<uint8_t> bytes =
        *serialize_predicted_frame(f.frame, f.reference.mesh, coding);
    for (size_t i = 0; i < bytes.size(); ++i) {
      std::vector<uint8_t> bad = bytes;
      bad[i] ^= 0x5a;
      auto decoded = decode_predicted_frame(bad, f.reference, kQp, 1u << 20, minor_of(coding));
      if (!decoded.ok()) {
        const StatusCode code = decoded.status().code();
        EXPECT_TRUE(code == StatusCode::kCorruptStream || code == StatusCode::kLimitExceeded)
            << name(coding) << " byte " << i << ": " << decoded.status().to_string();
      }
    }
  }
}

// The locator finds the section the serializer wrote (between the labels and the remainder
// size) and reports every truncation before the section's end as corrupt.
TEST(PredictedFrame, ResidualSectionLocatorFindsTheSectionAndRejectsTruncation) {
  const Fixture f = make_fixture();
  const std::vector<uint8_t> good = *serialize_predicted_frame(f.frame, f.reference.mesh);
  const SectionSpan at = residual_section(good);
  ASSERT_LT(at.start, at.begin);
  ASSERT_LT(at.begin, at.end);
  fmt::ByteReader after(std::span<const uint8_t>(good).subspan(at.end));
  auto remainder_size = after.read_varint();  // what follows is the remainder's size
  ASSERT_TRUE(remainder_size.ok());
  EXPECT_EQ(*remainder_size, after.remaining());
  for (size_t n = 0; n < at.end; ++n) {
    auto s = locate_residual_section(std::span<const uint8_t>(good).first(n));
    ASSERT_FALSE(s.ok()) << n;
    EXPECT_EQ(s.status().code(), StatusCode::kCorruptStream) << n;
  }
}

// The range-coded section alone: garbage of any length in its place parses to an error or to
// in-range residuals, never a crash; the true section with a byte more or less is an error.
TEST(PredictedFrame, GarbageRangeCodedResidualsFailOrParse) {
  const Fixture f = make_fixture();
  const std::vector<uint8_t> good = *serialize_predicted_frame(f.frame, f.reference.mesh);
  const SectionSpan at = residual_section(good);
  std::vector<uint8_t> section(good.begin() + std::ptrdiff_t(at.begin),
                               good.begin() + std::ptrdiff_t(at.end));
  ASSERT_GE(section.size(), 4u);
  EXPECT_TRUE(
      parse_predicted_frame(with_residual_section(good, section), f.reference.mesh, 1u << 20, 2)
          .ok());
  std::vector<uint8_t> longer = section, shorter = section;
  longer.push_back(0);
  shorter.pop_back();
  for (const auto& bad : {longer, shorter}) {
    auto r = parse_predicted_frame(with_residual_section(good, bad), f.reference.mesh, 1u << 20, 2);
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << r.status().to_string();
  }
  std::mt19937 rng(9);
  size_t parsed = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> garbage(rng() % 400);
    for (uint8_t& b : garbage) b = uint8_t(rng());
    auto r =
        parse_predicted_frame(with_residual_section(good, garbage), f.reference.mesh, 1u << 20, 2);
    if (r.ok()) {
      ++parsed;
      EXPECT_EQ(r->residuals.size(), f.frame.residuals.size());
    } else {
      EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << r.status().to_string();
    }
  }
  EXPECT_LT(parsed, 30u);
}

TEST(PredictedFrame, RejectsLabelsAndWeldsOutOfRange) {
  Fixture f = make_fixture();
  PredictedFrame bad_label = f.frame;
  bad_label.labels[0] = 9;
  EXPECT_FALSE(serialize_predicted_frame(bad_label, f.reference.mesh).ok());
  PredictedFrame bad_weld = f.frame;
  Mesh rem = test::uv_sphere(1.0f, 3, 4);
  std::vector<uint32_t> weld(rem.vertex_count(), 100000);
  bad_weld.remainder = *encode_labelled_mesh(rem, weld, {kQp, 7});
  auto decoded = reconstruct_predicted(f.reference, bad_weld, kQp, 1u << 20);
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruptStream);
}

TEST(PredictedFrame, NoReuseIsTheRemainderAlone) {
  Fixture f = make_fixture();
  PredictedFrame none;
  none.labels.assign(f.reference.mesh.triangle_count(), 0);
  none.remainder = *encode_keyframe(test::uv_sphere(2.0f, 5, 6), {kQp, 7});
  // A keyframe payload has no weld attribute: a predicted remainder must have one.
  EXPECT_FALSE(reconstruct_predicted(f.reference, none, kQp, 1u << 20).ok());
  Mesh rem = test::uv_sphere(2.0f, 5, 6);
  none.remainder =
      *encode_labelled_mesh(rem, std::vector<uint32_t>(rem.vertex_count(), 0), {kQp, 7});
  auto decoded = reconstruct_predicted(f.reference, none, kQp, 1u << 20);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(decoded->mesh.triangle_count(), rem.triangle_count());
}

// ---- Format 1.8: splits of reused triangles ---------------------------------------------

// The fixture's reused region: its triangles with canonical corners (positions left at 0).
Mesh fixture_region(const Fixture& f) {
  const Mesh& ref = f.reference.mesh;
  const ReuseLayout layout = reuse_layout(ref, f.frame.labels);
  Mesh region;
  for (uint32_t t = 0; t < ref.triangle_count(); ++t)
    if (f.frame.labels[t]) {
      Triangle c;
      for (int k = 0; k < 3; ++k) c[size_t(k)] = layout.slot[ref.triangles[t][size_t(k)]];
      region.triangles.push_back(c);
    }
  region.positions.assign(layout.vertices.size(), Vec3f{0, 0, 0});
  return region;
}

// The first edge of region triangle `t` that has (`inside`) or has not a triangle across it;
// 0 when there is none.
uint8_t edge_of(const Mesh& region, uint32_t t, bool inside) {
  for (uint8_t k = 1; k <= 3; ++k) {
    Mesh probe = region;
    if (ReuseRefiner(probe).place(t, k).ok() == inside) return k;
  }
  return 0;
}

// The fixture with three splits inside its reuse: a centroid, an edge between two reused
// triangles, and a centroid of a triangle the first split made.
Fixture split_fixture() {
  Fixture f = make_fixture();
  const Mesh region = fixture_region(f);
  const uint8_t edge = edge_of(region, 20, true);
  EXPECT_NE(edge, 0);
  const uint32_t reused_triangles = uint32_t(region.triangle_count());
  f.frame.splits = {{3, 0, 2}, {20, edge, -3}, {reused_triangles, 0, 1}};
  return f;
}

TEST(ReuseSplits, PayloadRoundTripsAndTheRegionIsSplitBeforeTheRemainder) {
  const Fixture f = split_fixture();
  const Mesh& ref = f.reference.mesh;
  auto bytes = serialize_predicted_frame(f.frame, ref);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  EXPECT_NE((*bytes)[0] & 0x40, 0);
  EXPECT_EQ(predicted_payload_minor(*bytes), kMinorReuseSplits);
  auto parsed = parse_predicted_frame(*bytes, ref, 1u << 20, kMinorReuseSplits);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->splits, f.frame.splits);
  EXPECT_EQ(parsed->residuals, f.frame.residuals);
  // In a 1.7 stream the bit is corrupt; a 1.7 decoder stops on it in a 1.8 stream.
  EXPECT_EQ(parse_predicted_frame(*bytes, ref, 1u << 20, kMinorFloodLabels).status().code(),
            StatusCode::kCorruptStream);
  EXPECT_EQ(check_payload_flags((*bytes)[0], kMinorReuseSplits, kMinorFloodLabels).code(),
            StatusCode::kUnsupportedVersion);

  PredictedFrame plain = f.frame;
  plain.splits.clear();
  auto without = reconstruct_predicted(f.reference, plain, kQp, 1u << 20);
  auto with = decode_predicted_frame(*bytes, f.reference, kQp, 1u << 20);
  ASSERT_TRUE(without.ok()) << without.status().to_string();
  ASSERT_TRUE(with.ok()) << with.status().to_string();
  const size_t reused = reuse_layout(ref, f.frame.labels).vertices.size();
  size_t reused_triangles = 0;
  for (uint32_t l : f.frame.labels) reused_triangles += l != 0;
  // The region as the refiner splits the unsplit decode's region.
  Mesh region;
  region.positions.assign(without->mesh.positions.begin(),
                          without->mesh.positions.begin() + std::ptrdiff_t(reused));
  region.triangles.assign(without->mesh.triangles.begin(),
                          without->mesh.triangles.begin() + std::ptrdiff_t(reused_triangles));
  ASSERT_TRUE(
      apply_reuse_splits(region, f.frame.splits, residual_step(ref, kQp), 1u << 20, {}).ok());
  const Mesh& out = with->mesh;
  ASSERT_EQ(out.vertex_count(), without->mesh.vertex_count() + 3);
  ASSERT_EQ(out.triangle_count(), without->mesh.triangle_count() + 6);
  EXPECT_TRUE(std::equal(region.positions.begin(), region.positions.end(), out.positions.begin()));
  EXPECT_TRUE(std::equal(region.triangles.begin(), region.triangles.end(), out.triangles.begin()));
  // The remainder's new vertices come after the split vertices, unchanged, and its welded
  // corners are the same reused vertices.
  EXPECT_TRUE(std::equal(without->mesh.positions.begin() + std::ptrdiff_t(reused),
                         without->mesh.positions.end(),
                         out.positions.begin() + std::ptrdiff_t(reused + 3)));
  for (size_t t = reused_triangles; t < without->mesh.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = without->mesh.triangles[t][size_t(k)];
      const uint32_t b = out.triangles[t + 6][size_t(k)];
      EXPECT_EQ(b, a < reused ? a : a + 3);
    }
  EXPECT_EQ(test::every_edge_twice(out), test::every_edge_twice(without->mesh));
  // Split vertices take the next ids, with no source.
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(with->vertex_ids[reused + i], f.reference.next_id + i);
    EXPECT_EQ(with->source_vertex[reused + i], DecodedFrame::kNoSource);
  }
  // Each split vertex lies off its base by its offset: the first one at its triangle's
  // centroid, 2 steps along the normal.
  const double step = residual_step(ref, kQp);
  const Triangle& t3 = without->mesh.triangles[3];
  double off2 = 0;
  for (size_t a = 0; a < 3; ++a) {
    const double c =
        (double(without->mesh.positions[t3[0]][a]) + double(without->mesh.positions[t3[1]][a]) +
         double(without->mesh.positions[t3[2]][a])) /
        3.0;
    off2 += (double(out.positions[reused][a]) - c) * (double(out.positions[reused][a]) - c);
  }
  EXPECT_NEAR(std::sqrt(off2), 2 * step, 1e-6);
}

TEST(ReuseSplits, CorruptSplitFieldsFail) {
  const Fixture f = split_fixture();
  const Mesh& ref = f.reference.mesh;
  const std::vector<uint8_t> good = *serialize_predicted_frame(f.frame, ref);
  const size_t at = locate_residual_section(good)->end;  // the Split count varint
  ASSERT_EQ(good[at], 3);
  auto decode = [&](const std::vector<uint8_t>& bytes) {
    return decode_predicted_frame(bytes, f.reference, kQp, 1u << 20).status().code();
  };
  std::vector<uint8_t> none = good;
  none[at] = 0;
  EXPECT_EQ(decode(none), StatusCode::kCorruptStream);
  // More splits than were coded: the range coder may read them from its last bytes (a
  // split of zeros), but the frame then has another vertex count than its chunk says (the
  // decoder's check, spec/FORMAT.md "Decoding process"); far more read past the end.
  const size_t good_vertices =
      decode_predicted_frame(good, f.reference, kQp, 1u << 20)->mesh.vertex_count();
  for (int count : {4, 40}) {
    std::vector<uint8_t> more = good;
    more[at] = uint8_t(count);
    auto decoded = decode_predicted_frame(more, f.reference, kQp, 1u << 20);
    if (decoded.ok())
      EXPECT_NE(decoded->mesh.vertex_count(), good_vertices) << count;
    else
      EXPECT_EQ(decoded.status().code(), StatusCode::kCorruptStream) << count;
  }
  std::vector<uint8_t> forty = good;
  forty[at] = 40;
  EXPECT_EQ(decode(forty), StatusCode::kCorruptStream);
  // More splits than reused triangles, or than 16 per byte of the field.
  std::vector<uint8_t> many(good.begin(), good.begin() + std::ptrdiff_t(at));
  fmt::ByteWriter w;
  w.put_varint(100000);
  many.insert(many.end(), w.bytes().begin(), w.bytes().end());
  many.insert(many.end(), good.begin() + std::ptrdiff_t(at + 1), good.end());
  EXPECT_EQ(decode(many), StatusCode::kCorruptStream);
  // A split of the region's boundary.
  const Mesh region = fixture_region(f);
  uint32_t rim = 0;
  while (rim < region.triangle_count() && edge_of(region, rim, false) == 0) ++rim;
  ASSERT_LT(rim, region.triangle_count());
  PredictedFrame boundary = f.frame;
  boundary.splits = {{rim, edge_of(region, rim, false), 0}};
  auto boundary_bytes = serialize_predicted_frame(boundary, ref);
  ASSERT_TRUE(boundary_bytes.ok());
  EXPECT_EQ(decode(*boundary_bytes), StatusCode::kCorruptStream);
  const size_t reused_triangles = region.triangle_count();
  PredictedFrame past = f.frame;
  past.splits = {{uint32_t(reused_triangles), 0, 0}};
  EXPECT_EQ(decode(*serialize_predicted_frame(past, ref)), StatusCode::kCorruptStream);
  // Every prefix fails, every flipped byte fails cleanly or decodes.
  for (size_t n = 0; n < good.size(); ++n) {
    std::vector<uint8_t> prefix(good.begin(), good.begin() + std::ptrdiff_t(n));
    EXPECT_NE(decode(prefix), StatusCode::kOk) << n;
  }
  for (size_t i = 0; i < good.size(); ++i) {
    std::vector<uint8_t> bad = good;
    bad[i] ^= 0x5a;
    const StatusCode code = decode(bad);
    EXPECT_TRUE(code == StatusCode::kOk || code == StatusCode::kCorruptStream ||
                code == StatusCode::kLimitExceeded)
        << i;
  }
}

// ---- Format 1.4: the seam fill derived by the decoder ------------------------------------

// A reference sphere reused but for scattered single triangles and one pair, with no
// remainder: the fill rule closes every hole, so the decoded frame is the reference again.
TEST(DerivedFill, DecoderClosesTheGapsItself) {
  const DecodedFrame reference = keyframe_state(test::uv_sphere(1.0f, 10, 14));
  const Mesh& ref = reference.mesh;
  PredictedFrame frame;
  frame.labels.assign(ref.triangle_count(), 1);
  for (size_t t : {5u, 33u, 60u, 61u, 97u}) frame.labels[t] = 0;
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  frame.patches.push_back(
      *quantize_motion(identity, {0, 0, 0}, residual_step(ref, kQp), ResidualMode::kNone));
  frame.derived_fill = true;
  // The labels as runs (by default coded by their neighbours, format 1.6).
  auto bytes = serialize_predicted_frame(frame, ref, ResidualCoding::kRange, LabelCoding::kRuns);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
  EXPECT_EQ((*bytes)[0], 0x05);  // range-coded residuals (none here) and the derived fill
  EXPECT_EQ(predicted_payload_minor(*bytes), 4);
  auto decoded = decode_predicted_frame(*bytes, reference, kQp, 1u << 20, 4);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(decoded->mesh.vertex_count(), ref.vertex_count());
  ASSERT_EQ(decoded->mesh.triangle_count(), ref.triangle_count());
  EXPECT_TRUE(test::every_edge_twice(decoded->mesh));
  // Without the flag the same labels leave five holes.
  PredictedFrame coded = frame;
  coded.derived_fill = false;
  auto open = reconstruct_predicted(reference, coded, kQp, 1u << 20);
  ASSERT_TRUE(open.ok());
  EXPECT_EQ(open->mesh.triangle_count(), ref.triangle_count() - 5);
  // A 1.3 stream has no such flag; a 1.3 decoder stops on it in a 1.4 stream.
  EXPECT_EQ(parse_predicted_frame(*bytes, ref, 1u << 20, 3).status().code(),
            StatusCode::kCorruptStream);
  EXPECT_EQ(check_payload_flags((*bytes)[0], 4, 3).code(), StatusCode::kUnsupportedVersion);
  EXPECT_TRUE(check_payload_flags((*bytes)[0], 4, 4).ok());
  // The triangle limit counts the fill.
  EXPECT_EQ(decode_predicted_frame(*bytes, reference, kQp, ref.triangle_count() - 1, 4)
                .status()
                .code(),
            StatusCode::kLimitExceeded);
}

// ---- Format 1.3: remainders welded by position -------------------------------------------

// The fixture's frame as the encoder codes it: the remainder's welded vertices at the decoded
// positions of their reused vertices, coded by encode_welded_remainder(); `attribute` is the
// same frame with the weld attribute.
struct WeldFixture {
  DecodedFrame reference;
  DecodedFrame reused;  // the reused region as decoded
  Mesh remainder;
  std::vector<uint32_t> weld;
  PredictedFrame frame, attribute;
};

WeldFixture make_weld_fixture() {
  Fixture f = make_fixture();
  WeldFixture w;
  w.reference = f.reference;
  PredictedFrame reuse_only = f.frame;
  reuse_only.remainder.clear();
  w.reused = *reconstruct_predicted(f.reference, reuse_only, kQp, 1u << 20);
  w.remainder = fixture_remainder(f.reference.mesh, f.frame.labels, &w.reused.mesh, w.weld);
  const double step = residual_step(f.reference.mesh, kQp);
  auto coded = encode_welded_remainder(w.remainder, w.weld, w.reused.mesh, step, {kQp, 7});
  EXPECT_TRUE(coded.ok()) << coded.status().to_string();
  w.frame = f.frame;
  w.frame.remainder = coded->bytes;
  w.frame.weld_radius = coded->weld_radius;
  w.frame.weld_exceptions = coded->weld_exceptions;
  w.attribute = f.frame;
  w.attribute.remainder = *encode_labelled_mesh(w.remainder, w.weld, {kQp, 7});
  return w;
}

// A decoded frame's triangles independent of the order of its new vertices: each corner a
// reused vertex {1, index} or a new one {0, position bits}, each triangle turned to start at
// its least corner, sorted; then the new vertices, sorted.
using Corner = std::array<uint32_t, 4>;
std::pair<std::vector<std::array<Corner, 3>>, std::vector<Corner>> shape(const Mesh& m,
                                                                         size_t reused) {
  auto corner = [&](uint32_t v) -> Corner {
    if (v < reused) return {1, v, 0, 0};
    Corner c{0, 0, 0, 0};
    std::memcpy(&c[1], m.positions[v].data(), sizeof(Vec3f));
    return c;
  };
  std::vector<std::array<Corner, 3>> triangles;
  for (const Triangle& t : m.triangles) {
    std::array<Corner, 3> c{corner(t[0]), corner(t[1]), corner(t[2])};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    triangles.push_back(c);
  }
  std::sort(triangles.begin(), triangles.end());
  std::vector<Corner> fresh;
  for (uint32_t v = uint32_t(reused); v < m.vertex_count(); ++v) fresh.push_back(corner(v));
  std::sort(fresh.begin(), fresh.end());
  return {triangles, fresh};
}

TEST(PositionWelds, RoundTripGivesTheAttributeFormsMesh) {
  const WeldFixture w = make_weld_fixture();
  const Mesh& ref = w.reference.mesh;
  ASSERT_GT(w.frame.weld_radius, 0u);
  ASSERT_LE(w.frame.weld_radius, kMaxWeldRadius);
  const std::vector<uint8_t> bytes = *serialize_predicted_frame(w.frame, ref);
  const std::vector<uint8_t> attribute = *serialize_predicted_frame(w.attribute, ref);
  EXPECT_EQ(bytes[0], 3);  // range-coded residuals, welds by position
  EXPECT_EQ(predicted_payload_minor(bytes), 3);
  EXPECT_EQ(predicted_payload_minor(attribute), 2);
  EXPECT_LT(bytes.size(), attribute.size());
  auto parsed = parse_predicted_frame(bytes, ref, 1u << 20, 3);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->weld_radius, w.frame.weld_radius);
  EXPECT_EQ(parsed->weld_exceptions, w.frame.weld_exceptions);
  EXPECT_EQ(parsed->remainder, w.frame.remainder);
  EXPECT_EQ(parsed->residuals, w.frame.residuals);
  // The same mesh as the attribute form: reused vertices, the same welded triangles and new
  // vertices (only the new vertices' order may differ), closed like the reference.
  auto a = decode_predicted_frame(bytes, w.reference, kQp, 1u << 20, 3);
  auto b = decode_predicted_frame(attribute, w.reference, kQp, 1u << 20, 2);
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  const size_t reused = w.reused.mesh.vertex_count();
  ASSERT_EQ(a->mesh.vertex_count(), b->mesh.vertex_count());
  EXPECT_EQ(a->mesh.triangle_count(), b->mesh.triangle_count());
  EXPECT_TRUE(std::equal(a->mesh.positions.begin(),
                         a->mesh.positions.begin() + std::ptrdiff_t(reused),
                         b->mesh.positions.begin()));
  EXPECT_EQ(shape(a->mesh, reused), shape(b->mesh, reused));
  EXPECT_TRUE(test::every_edge_twice(a->mesh));
  EXPECT_EQ(a->next_id, b->next_id);
  // The radius covers the welded points: one step less loses welds the rule then misses.
  PredictedFrame smaller = w.frame;
  smaller.weld_radius = 1;
  auto c = reconstruct_predicted(w.reference, smaller, kQp, 1u << 20);
  ASSERT_TRUE(c.ok()) << c.status().to_string();
  EXPECT_GT(c->mesh.vertex_count(), a->mesh.vertex_count());
}

// The encoder checks the rule on what Draco decodes. Where the rule would weld a new vertex
// (one placed on a seam vertex) or miss a weld (one to a reused vertex inside the region, not on
// its boundary), those points become exceptions, and the frame decodes to the attribute form's
// mesh; where exceptions would cost more than the attribute (every new vertex on a seam vertex),
// it falls back to the weld attribute.
TEST(PositionWelds, EncoderCorrectsOrFallsBackWhereTheRuleWouldMisweld) {
  const WeldFixture w = make_weld_fixture();
  const Mesh& ref = w.reference.mesh;
  const double step = residual_step(ref, kQp);
  const std::vector<uint32_t> candidates =
      weld_candidates(w.reused.mesh.triangles, w.reused.mesh.vertex_count());
  ASSERT_FALSE(candidates.empty());
  // The coded frame; it must decode to the attribute form's mesh.
  auto coded_form = [&](const Mesh& rem, const std::vector<uint32_t>& weld) {
    auto coded = encode_welded_remainder(rem, weld, w.reused.mesh, step, {kQp, 7});
    EXPECT_TRUE(coded.ok()) << coded.status().to_string();
    PredictedFrame frame = w.frame, attribute = w.frame;
    frame.remainder = coded->bytes;
    frame.weld_radius = coded->weld_radius;
    frame.weld_exceptions = coded->weld_exceptions;
    attribute.remainder = *encode_labelled_mesh(rem, weld, {kQp, 7});
    attribute.weld_radius = 0;
    attribute.weld_exceptions.clear();
    if (coded->weld_radius == 0) {
      EXPECT_EQ(coded->bytes, attribute.remainder);
    }
    auto a = reconstruct_predicted(w.reference, frame, kQp, 1u << 20);
    auto b = reconstruct_predicted(w.reference, attribute, kQp, 1u << 20);
    EXPECT_TRUE(a.ok() && b.ok());
    if (a.ok() && b.ok()) {
      const size_t reused = w.reused.mesh.vertex_count();
      EXPECT_EQ(shape(a->mesh, reused), shape(b->mesh, reused));
    }
    return *coded;
  };
  EXPECT_GT(coded_form(w.remainder, w.weld).weld_radius, 0u);

  Mesh near_seam = w.remainder;  // a new vertex on a seam vertex
  const size_t fresh = size_t(std::find(w.weld.begin(), w.weld.end(), 0u) - w.weld.begin());
  ASSERT_LT(fresh, w.weld.size());
  near_seam.positions[fresh] = w.reused.mesh.positions[candidates[0]];
  const WeldedRemainder corrected = coded_form(near_seam, w.weld);
  EXPECT_GT(corrected.weld_radius, 0u);
  ASSERT_EQ(corrected.weld_exceptions.size(), 1u);
  EXPECT_EQ(corrected.weld_exceptions[0].value, 0u);

  uint32_t inside = 0;  // a reused vertex that is not a candidate
  while (std::binary_search(candidates.begin(), candidates.end(), inside)) ++inside;
  ASSERT_LT(inside, w.reused.mesh.vertex_count());
  Mesh to_inside = w.remainder;
  std::vector<uint32_t> weld = w.weld;
  const size_t welded = size_t(
      std::find_if(weld.begin(), weld.end(), [](uint32_t v) { return v != 0; }) - weld.begin());
  weld[welded] = inside + 1;
  to_inside.positions[welded] = w.reused.mesh.positions[inside];
  const WeldedRemainder to_inside_coded = coded_form(to_inside, weld);
  EXPECT_GT(to_inside_coded.weld_radius, 0u);
  ASSERT_EQ(to_inside_coded.weld_exceptions.size(), 1u);
  EXPECT_EQ(to_inside_coded.weld_exceptions[0].value, inside + 1);

  Mesh all_near = w.remainder;  // every new vertex on a seam vertex: the attribute is smaller
  size_t moved = 0;
  for (size_t i = 0; i < w.weld.size(); ++i)
    if (w.weld[i] == 0)
      all_near.positions[i] = w.reused.mesh.positions[candidates[moved++ % candidates.size()]];
  ASSERT_GT(moved, 20u);
  EXPECT_EQ(coded_form(all_near, w.weld).weld_radius, 0u);
}

// The rule on a square fan: the centre is inside the region (not a candidate); a point welds
// to the nearest ring vertex within the radius, the smallest index among equally near ones;
// two points may weld to one vertex; a point that is not finite is corrupt.
TEST(PositionWelds, RuleWeldsToTheNearestBoundaryVertex) {
  Mesh fan;
  fan.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  fan.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  EXPECT_EQ(weld_candidates(fan.triangles, fan.vertex_count()),
            (std::vector<uint32_t>{1, 2, 3, 4}));
  const std::vector<Vec3f> points = {{0, 0, 0},      {0.95f, 0, 0},   {0, -0.95f, 0},
                                     {-1, 0.05f, 0}, {-1, -0.05f, 0}, {5, 5, 5}};
  auto near = weld_by_position(fan, points, 0.1);
  ASSERT_TRUE(near.ok()) << near.status().to_string();
  EXPECT_EQ(*near, (std::vector<uint32_t>{0, 2, 5, 4, 4, 0}));
  auto tie = weld_by_position(fan, points, 1.0);  // the centre: all four at distance 1
  ASSERT_TRUE(tie.ok());
  EXPECT_EQ((*tie)[0], 2u);
  auto just_under = weld_by_position(fan, points, std::nextafter(1.0, 0.0));
  ASSERT_TRUE(just_under.ok());
  EXPECT_EQ((*just_under)[0], 0u);
  std::vector<Vec3f> bad = points;
  bad[2][1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(weld_by_position(fan, bad, 0.1).status().code(), StatusCode::kCorruptStream);
  bad[2][1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(weld_by_position(fan, bad, 0.1).status().code(), StatusCode::kCorruptStream);
  // Points far outside the int32 range of cells are clamped into it, and still weld right.
  Mesh far = fan;
  for (Vec3f& p : far.positions) p[0] += 3e30f;
  const std::vector<Vec3f> far_points = {far.positions[1], {3e30f, 0, 0}};
  auto clamped = weld_by_position(far, far_points, 1e-20);
  ASSERT_TRUE(clamped.ok()) << clamped.status().to_string();
  EXPECT_EQ((*clamped)[0], 2u);
}

// The rule's definitions written out plainly: candidates from counting each undirected edge
// over all triangles, welds from comparing every point with every candidate. The decoder's
// grid search must agree with it on a region with holes, a non-manifold edge and repeated
// corners, at radii from below the point spacing to several cells, with points scattered
// near the candidates and far from them.
TEST(PositionWelds, SearchAgreesWithComparingEveryPair) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  Mesh region;
  const int n = 12;  // an n x n grid of vertices, two triangles a square, some squares left out
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      region.positions.push_back(
          {float(x) + 0.3f * unit(rng), float(y) + 0.3f * unit(rng), 0.2f * unit(rng)});
  auto at = [&](int x, int y) { return uint32_t(y * n + x); };
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      if ((x * 7 + y * 3) % 5 == 0) continue;  // holes
      region.triangles.push_back({at(x, y), at(x + 1, y), at(x + 1, y + 1)});
      region.triangles.push_back({at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    }
  region.triangles.push_back({at(2, 2), at(3, 3), at(7, 7)});  // a third triangle on an edge
  region.triangles.push_back({at(5, 5), at(5, 5), at(9, 1)});  // repeated corners

  std::map<std::pair<uint32_t, uint32_t>, int> edge_count;
  for (const Triangle& t : region.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[size_t(k)], b = t[size_t((k + 1) % 3)];
      if (a != b) ++edge_count[{std::min(a, b), std::max(a, b)}];
    }
  std::vector<uint32_t> expected_candidates;
  for (uint32_t v = 0; v < region.vertex_count(); ++v)
    if (std::any_of(edge_count.begin(), edge_count.end(), [&](const auto& e) {
          return e.second == 1 && (e.first.first == v || e.first.second == v);
        }))
      expected_candidates.push_back(v);
  const std::vector<uint32_t> candidates = weld_candidates(region.triangles, region.vertex_count());
  ASSERT_EQ(candidates, expected_candidates);

  std::vector<Vec3f> points;
  std::normal_distribution<float> jitter(0.0f, 0.3f);
  for (int k = 0; k < 400; ++k) {
    Vec3f p = region.positions[size_t(rng() % region.vertex_count())];
    for (float& c : p) c += jitter(rng);
    points.push_back(p);
  }
  for (int k = 0; k < 100; ++k) points.push_back({20 * unit(rng), 20 * unit(rng), unit(rng)});
  points.push_back(region.positions[candidates[3]]);  // exactly on a candidate
  for (double radius : {0.01, 0.1, 0.25, 0.5, 0.9, 2.0}) {
    auto got = weld_by_position(region, points, radius);
    ASSERT_TRUE(got.ok()) << got.status().to_string();
    size_t welded = 0;
    for (size_t i = 0; i < points.size(); ++i) {
      double best_d2 = radius * radius;
      uint32_t best = 0;
      for (uint32_t c : candidates) {
        const Vec3f& q = region.positions[c];
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double d = double(points[i][size_t(a)]) - double(q[size_t(a)]);
          d2 += d * d;
        }
        if (d2 < best_d2 || (d2 == best_d2 && (best == 0 || c + 1 < best))) {  // r included
          best_d2 = d2;
          best = c + 1;
        }
      }
      ASSERT_EQ((*got)[i], best) << "point " << i << " at radius " << radius;
      welded += best != 0;
    }
    EXPECT_GT(welded, 0u) << radius;
    if (radius < 1.0) {
      EXPECT_LT(welded, points.size()) << radius;
    }
  }
}

// Every truncation, and the fields of 1.3: a radius of 0 or above the maximum, position welds
// without a remainder, the flag in a 1.2 stream, the flag cleared; a 1.2 decoder stops on the
// flag in a 1.3 stream with unsupported_version.
TEST(PositionWelds, CorruptAndTruncatedPayloadsFail) {
  const WeldFixture w = make_weld_fixture();
  const Mesh& ref = w.reference.mesh;
  const std::vector<uint8_t> bytes = *serialize_predicted_frame(w.frame, ref);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::unique_ptr<uint8_t[]> block(new uint8_t[n]);
    std::copy(bytes.begin(), bytes.begin() + std::ptrdiff_t(n), block.get());
    auto decoded = decode_predicted_frame(std::span<const uint8_t>(block.get(), n), w.reference,
                                          kQp, 1u << 20, 3);
    EXPECT_FALSE(decoded.ok()) << "prefix " << n;
  }
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[i] ^= 0x5a;
    auto decoded = decode_predicted_frame(bad, w.reference, kQp, 1u << 20, 3);
    if (!decoded.ok()) {
      const StatusCode code = decoded.status().code();
      EXPECT_TRUE(code == StatusCode::kCorruptStream || code == StatusCode::kLimitExceeded)
          << "byte " << i << ": " << decoded.status().to_string();
    }
  }
  // The payload rebuilt around its weld fields (right after the residual section): the radius,
  // the exceptions as (gap, value) pairs.
  const SectionSpan at = residual_section(bytes);
  auto with_fields = [&](uint64_t radius, std::vector<std::pair<uint64_t, uint64_t>> exceptions,
                         bool remainder) {
    fmt::ByteWriter out;
    out.put_bytes(std::span<const uint8_t>(bytes).first(at.end));
    out.put_varint(radius);
    out.put_varint(exceptions.size());
    for (const auto& [gap, value] : exceptions) {
      out.put_varint(gap);
      out.put_varint(value);
    }
    out.put_varint(remainder ? w.frame.remainder.size() : 0);
    if (remainder) out.put_bytes(w.frame.remainder);
    return out.take();
  };
  std::vector<std::pair<uint64_t, uint64_t>> coded_exceptions;
  uint64_t next = 0;
  for (const WeldException& e : w.frame.weld_exceptions) {
    coded_exceptions.push_back({e.point - next, e.value});
    next = e.point + 1;
  }
  auto with_radius = [&](uint64_t radius, bool remainder) {
    return with_fields(radius, coded_exceptions, remainder);
  };
  EXPECT_EQ(with_radius(w.frame.weld_radius, true), bytes);
  // Exceptions: a value past the reused vertices, a point past the remainder's, a point past
  // 2^32, more of them than the bytes can hold.
  const uint64_t u = w.frame.weld_radius;
  const uint64_t reused = w.reused.mesh.vertex_count();
  EXPECT_TRUE(
      decode_predicted_frame(with_fields(u, {{0, reused}}, true), w.reference, kQp, 1u << 20, 3)
          .ok());
  EXPECT_EQ(parse_predicted_frame(with_fields(u, {{0, reused + 1}}, true), ref, 1u << 20, 3)
                .status()
                .code(),
            StatusCode::kCorruptStream);
  auto past = decode_predicted_frame(with_fields(u, {{5, 0}, {100000, 0}}, true), w.reference, kQp,
                                     1u << 20, 3);
  EXPECT_EQ(past.status().code(), StatusCode::kCorruptStream) << past.status().to_string();
  EXPECT_EQ(parse_predicted_frame(with_fields(u, {{5, 0}, {(uint64_t(1) << 32) - 6, 0}}, true), ref,
                                  1u << 20, 3)
                .status()
                .code(),
            StatusCode::kCorruptStream);
  {
    fmt::ByteWriter out;
    out.put_bytes(std::span<const uint8_t>(bytes).first(at.end));
    out.put_varint(u);
    out.put_varint(uint64_t(1) << 40);
    out.put_varint(0);
    EXPECT_EQ(parse_predicted_frame(out.bytes(), ref, 1u << 20, 3).status().code(),
              StatusCode::kCorruptStream);
  }
  PredictedFrame unordered = w.frame;
  unordered.weld_exceptions = {{3, 0}, {3, 0}};
  EXPECT_EQ(serialize_predicted_frame(unordered, ref).status().code(),
            StatusCode::kInvalidArgument);
  for (uint64_t radius : {uint64_t(0), uint64_t(kMaxWeldRadius) + 1, uint64_t(1) << 40}) {
    auto r = parse_predicted_frame(with_radius(radius, true), ref, 1u << 20, 3);
    EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream) << radius;
  }
  EXPECT_TRUE(parse_predicted_frame(with_radius(kMaxWeldRadius, true), ref, 1u << 20, 3).ok());
  EXPECT_EQ(parse_predicted_frame(with_radius(1, false), ref, 1u << 20, 3).status().code(),
            StatusCode::kCorruptStream);
  PredictedFrame empty = w.frame;
  empty.remainder.clear();
  EXPECT_EQ(serialize_predicted_frame(empty, ref).status().code(), StatusCode::kInvalidArgument);
  std::vector<uint8_t> cleared = bytes;
  cleared[0] = 1;
  EXPECT_EQ(parse_predicted_frame(cleared, ref, 1u << 20, 3).status().code(),
            StatusCode::kCorruptStream);
  for (int minor : {0, 1, 2})
    EXPECT_EQ(parse_predicted_frame(bytes, ref, 1u << 20, uint16_t(minor)).status().code(),
              StatusCode::kCorruptStream)
        << minor;
  // The Flags rule as a 1.2 decoder applies it: bit 1 is unknown there.
  EXPECT_EQ(check_payload_flags(bytes[0], 3, 2).code(), StatusCode::kUnsupportedVersion);
  EXPECT_EQ(check_payload_flags(bytes[0], 2, 2).code(), StatusCode::kCorruptStream);
  EXPECT_TRUE(check_payload_flags(bytes[0], 3, 3).ok());
  EXPECT_TRUE(check_payload_flags(bytes[0], 4, 3).ok());
  EXPECT_EQ(check_payload_flags(0x02, 2, 3).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(check_payload_flags(0x04, 3, 3).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(check_payload_flags(0x04, 4, 3).code(), StatusCode::kUnsupportedVersion);
}

// An attacker collapses the reused region (vector residuals that cancel every position) and
// the remainder into one step around the origin: every point would be compared with every
// candidate. The search stops at its work cap with limit_exceeded instead.
TEST(PositionWelds, WorkCapStopsACollapsedRemainder) {
  const DecodedFrame reference = keyframe_state(test::uv_sphere(1.0f, 24, 32));
  const Mesh& ref = reference.mesh;
  const double step = residual_step(ref, kQp);
  PredictedFrame frame;
  frame.labels.assign(ref.triangle_count(), 0);
  for (size_t t = 0; t < ref.triangle_count(); t += 2) frame.labels[t] = 1;
  const std::array<double, 9> identity{1, 0, 0, 0, 1, 0, 0, 0, 1};
  frame.patches.push_back(*quantize_motion(identity, {0, 0, 0}, step, ResidualMode::kVector));
  const ReuseLayout layout = reuse_layout(ref, frame.labels);
  for (uint32_t v : layout.vertices)
    for (int a = 0; a < 3; ++a)
      frame.residuals.push_back(int32_t(-std::lround(ref.positions[v][size_t(a)] / step)));
  frame.remainder = *encode_keyframe(test::uv_sphere(1e-5f, 20, 20), {kQp, 7});
  frame.weld_radius = 1 << kWeldRadiusBits;  // one step
  const std::vector<uint8_t> bytes = *serialize_predicted_frame(frame, ref);
  auto decoded = decode_predicted_frame(bytes, reference, kQp, 1u << 20, 3);
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kLimitExceeded) << decoded.status().to_string();
  // The rule alone, on a region whose every vertex is at one point.
  Mesh collapsed;
  collapsed.positions.assign(3000, Vec3f{0.5f, 0.5f, 0.5f});
  for (uint32_t t = 0; t < 1000; ++t) collapsed.triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  const std::vector<Vec3f> points(3000, Vec3f{0.5f, 0.5f, 0.5f});
  EXPECT_EQ(weld_by_position(collapsed, points, 1e-3).status().code(), StatusCode::kLimitExceeded);
}

}  // namespace
}  // namespace mc
