// Predicted-frame payload (formats 1.1 and 1.2): syntax round trip with both residual codings
// (zstd varints, range-coded), the decoding process (reused vertices moved and offset,
// remainder welded, persistent ids), the Flags byte against the stream's minor version, frozen
// 1.2 payload bytes, and untrusted input.
#include "codec/predicted_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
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
  // Remainder: the other triangles, their reused corners welded.
  Mesh rem;
  std::vector<uint32_t> weld;
  std::vector<uint32_t> index(ref.vertex_count(), UINT32_MAX);
  for (size_t t = n / 2; t < n; ++t) {
    Triangle tri;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = ref.triangles[t][size_t(k)];
      if (index[v] == UINT32_MAX) {
        index[v] = uint32_t(rem.positions.size());
        rem.positions.push_back(ref.positions[v]);
        weld.push_back(layout.slot[v] == UINT32_MAX ? 0 : layout.slot[v] + 1);
      }
      tri[size_t(k)] = index[v];
    }
    rem.triangles.push_back(tri);
  }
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

// Flags: bit 0 (range-coded residuals) is valid from format 1.2 on; bits 1-7 are reserved
// (corrupt) unless the stream is newer than this decoder (unsupported version).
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
      for (int minor : {1, 2}) {
        auto r = parse_predicted_frame(bad, ref, 1u << 20, uint16_t(minor));
        EXPECT_EQ(r.status().code(), StatusCode::kCorruptStream)
            << "bit " << bit << ", minor " << minor << ": " << r.status().to_string();
        auto d = decode_predicted_frame(bad, f.reference, kQp, 1u << 20, uint16_t(minor));
        EXPECT_EQ(d.status().code(), StatusCode::kCorruptStream);
      }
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
  frame.patches.push_back(
      *quantize_motion({c, -s, 0, s, c, 0, 0, 0, 1}, {0.02, 0, -0.01}, step, ResidualMode::kNormal));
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
  auto bytes = serialize_predicted_frame(frame, reference.mesh);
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
  EXPECT_EQ(decoded->next_id, f.reference.next_id + (decoded->mesh.vertex_count() -
                                                     layout.vertices.size()));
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
  EXPECT_TRUE(parse_predicted_frame(with_residual_section(good, section), f.reference.mesh,
                                    1u << 20, 2).ok());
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
    auto r = parse_predicted_frame(with_residual_section(good, garbage), f.reference.mesh,
                                   1u << 20, 2);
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
  none.remainder = *encode_labelled_mesh(rem, std::vector<uint32_t>(rem.vertex_count(), 0),
                                         {kQp, 7});
  auto decoded = reconstruct_predicted(f.reference, none, kQp, 1u << 20);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  EXPECT_EQ(decoded->mesh.triangle_count(), rem.triangle_count());
}

}  // namespace
}  // namespace mc
