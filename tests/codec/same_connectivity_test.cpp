// Tests of codec/same_connectivity: a frame with the previous input frame's triangles is coded
// by its own vertex correspondence (one patch, vector residuals, no remainder), decodes with
// the reference's connectivity within the bound, and is refused when the triangles differ.
// End to end: horse-gallop (../shared/corpus/real, 8,431 vertices, the same triangles every
// frame) becomes predicted frames at about the keyframes' error.
#include "codec/same_connectivity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "codec/encoder.h"
#include "codec/frame_predictor.h"
#include "codec/mesh_io.h"
#include "format/byte_io.h"
#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

// The sphere bent and stretched: every vertex moves, not rigidly.
Mesh deformed(const Mesh& m, double amount) {
  Mesh out = m;
  for (Vec3f& p : out.positions) {
    const double z = p[2];
    p[0] = float(p[0] + amount * z * z);
    p[1] = float(p[1] * (1.0 + amount * z));
    p[2] = float(z + 0.3 * amount);
  }
  return out;
}

DecodedFrame decoded_keyframe(const Mesh& m, const KeyframeSettings& settings) {
  auto key = encode_keyframe(m, settings);
  EXPECT_TRUE(key.ok());
  auto mesh = decode_keyframe(*key);
  EXPECT_TRUE(mesh.ok());
  return keyframe_state(std::move(*mesh));
}

TEST(SameConnectivity, DeformedFrameIsCodedByItsOwnCorrespondence) {
  const KeyframeSettings settings;
  const Mesh previous = test::uv_sphere(1.0f, 24, 48);
  const Mesh frame = deformed(previous, 0.08);
  const DecodedFrame reference = decoded_keyframe(previous, settings);
  const double max_error = 1e-3;
  auto plan = predict_same_connectivity(reference, previous, frame, settings, max_error);
  ASSERT_TRUE(plan.ok()) << plan.status().to_string();
  ASSERT_TRUE(plan->has_value());
  EXPECT_TRUE((*plan)->remainder.empty());
  ASSERT_EQ((*plan)->patches.size(), 1u);
  EXPECT_EQ((*plan)->patches[0].mode, ResidualMode::kVector);
  for (uint32_t l : (*plan)->labels) ASSERT_EQ(l, 1u);

  auto bytes = serialize_predicted_frame(**plan, reference.mesh);
  ASSERT_TRUE(bytes.ok());
  auto decoded = decode_predicted_frame(*bytes, reference, settings.quantization_bits, 1u << 28);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  // The reference's connectivity and vertex ids, at the new positions: within the bound of
  // the frame's vertices (and, with the triangles in correspondence, of its surface).
  EXPECT_EQ(decoded->mesh.triangles, reference.mesh.triangles);
  EXPECT_EQ(decoded->vertex_ids, reference.vertex_ids);
  const double bound = max_error * bounding_box(frame).diagonal();
  EXPECT_TRUE(test::every_vertex_near(decoded->mesh, frame, bound));
  EXPECT_TRUE(test::every_vertex_near(frame, decoded->mesh, bound));
  EXPECT_LT(bytes->size(), encode_keyframe(frame, settings)->size());
}

TEST(SameConnectivity, OtherTrianglesAreRefused) {
  const KeyframeSettings settings;
  const Mesh previous = test::uv_sphere(1.0f, 24, 48);
  const DecodedFrame reference = decoded_keyframe(previous, settings);
  // A different tessellation, and the same one with one triangle's corners rotated the
  // other way (an orientation change).
  const Mesh other = test::uv_sphere(1.0f, 23, 48);
  Mesh flipped = deformed(previous, 0.02);
  std::swap(flipped.triangles[7][1], flipped.triangles[7][2]);
  for (const Mesh* frame : std::vector<const Mesh*>{&other, &flipped}) {
    auto plan = predict_same_connectivity(reference, previous, *frame, settings, 1e-3);
    ASSERT_TRUE(plan.ok());
    EXPECT_FALSE(plan->has_value());
  }
  // The right triangles, but a reference that is not the previous input's reconstruction.
  const Mesh frame = deformed(previous, 0.02);
  const DecodedFrame unrelated = decoded_keyframe(test::uv_sphere(1.0f, 10, 16), settings);
  auto plan = predict_same_connectivity(unrelated, previous, frame, settings, 1e-3);
  ASSERT_TRUE(plan.ok());
  EXPECT_FALSE(plan->has_value());
}

// The encoder on the real sequence: after the keyframe every frame is predicted by the same
// connectivity, decodes within the bound, and the stream is at least 1.8x smaller than the
// frames' own keyframes (2.07x over the whole sequence: README).
TEST(SameConnectivity, HorseGallopFramesArePredicted) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/horse-gallop/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  MatcherPredictor predictor;
  EncoderOptions options;
  options.predictor = &predictor;
  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, options);
  ASSERT_TRUE(encoder.ok());
  uint64_t draco = 0, predicted = 0;
  for (int i = 1; i <= 6; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.obj", i);
    auto frame = read_mesh(dir + name);
    ASSERT_TRUE(frame.ok());
    FrameStats stats;
    ASSERT_TRUE(encoder->add_frame(*frame, &stats).ok());
    if (i == 1) continue;
    EXPECT_EQ(stats.type, fmt::FrameType::kPredicted) << "frame " << i;
    EXPECT_EQ(predictor.last_stats().source, "same connectivity");
    EXPECT_EQ(encoder->last_decoded().triangle_count(), frame->triangle_count());
    EXPECT_TRUE(test::every_vertex_near(encoder->last_decoded(), *frame,
                                        1e-3 * bounding_box(*frame).diagonal()));
    draco += stats.draco_bytes;
    predicted += stats.bytes;
  }
  EXPECT_GT(double(draco) / double(predicted), 1.8);
}

}  // namespace
}  // namespace mc
