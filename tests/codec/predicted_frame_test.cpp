// Predicted-frame payload (format 1.1): syntax round trip, the decoding process (reused
// vertices moved and offset, remainder welded, persistent ids), and untrusted input.
#include "codec/predicted_frame.h"

#include <gtest/gtest.h>

#include <cmath>

#include "codec/keyframe_codec.h"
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

TEST(PredictedFrame, SyntaxRoundTrip) {
  const Fixture f = make_fixture();
  auto bytes = serialize_predicted_frame(f.frame, f.reference.mesh);
  ASSERT_TRUE(bytes.ok()) << bytes.status().to_string();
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

TEST(PredictedFrame, EveryTruncatedPayloadFailsCleanly) {
  const Fixture f = make_fixture();
  const std::vector<uint8_t> bytes = *serialize_predicted_frame(f.frame, f.reference.mesh);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> prefix(bytes.begin(), bytes.begin() + std::ptrdiff_t(n));
    auto decoded = decode_predicted_frame(prefix, f.reference, kQp, 1u << 20);
    EXPECT_FALSE(decoded.ok()) << "prefix " << n;
  }
}

TEST(PredictedFrame, FlippedBytesFailOrDecode) {
  const Fixture f = make_fixture();
  const std::vector<uint8_t> bytes = *serialize_predicted_frame(f.frame, f.reference.mesh);
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[i] ^= 0x5a;
    auto decoded = decode_predicted_frame(bad, f.reference, kQp, 1u << 20);
    if (!decoded.ok()) {
      const StatusCode code = decoded.status().code();
      EXPECT_TRUE(code == StatusCode::kCorruptStream || code == StatusCode::kLimitExceeded)
          << "byte " << i << ": " << decoded.status().to_string();
    }
  }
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
