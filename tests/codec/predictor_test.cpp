// Predicted frames end to end: the matcher-driven predictor in the encoder's closed loop, and
// the decoder reproducing the encoder's reconstruction exactly, with closed seams, the error
// bound, random access, persistent ids and corrupted predicted frames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_set>

#include "codec/decoder.h"
#include "codec/frame_predictor.h"
#include "codec/keyframe_codec.h"
#include "codec/label_coder.h"
#include "codec/mesh_io.h"
#include "corpus/generator.h"
#include "format/byte_io.h"
#include "matcher/closest_point.h"
#include "matcher/manifold.h"
#include "matcher/surface_distance.h"
#include "tests/codec/codec_test_util.h"

namespace mc {
namespace {

std::vector<Mesh> corpus_frames(corpus::Kind kind, uint32_t count) {
  corpus::GeneratorOptions o;
  o.kind = kind;
  o.frames = count;
  std::vector<Mesh> frames;
  for (uint32_t i = 0; i < count; ++i) {
    auto f = corpus::generate_frame(o, i);
    EXPECT_TRUE(f.ok());
    frames.push_back(f->mesh);
  }
  return frames;
}

struct Encoded {
  std::vector<uint8_t> bytes;
  std::vector<FrameStats> stats;
  std::vector<DecodedFrame> reconstructions;  // the encoder's
};

Encoded encode(const std::vector<Mesh>& frames, double max_error,
               double predicted_limit = EncoderOptions().predicted_limit) {
  PredictorOptions po;
  po.max_error = max_error;
  MatcherPredictor predictor(po);
  EncoderOptions eo;
  eo.predictor = &predictor;
  eo.predicted_limit = predicted_limit;
  fmt::MemorySink sink;
  auto encoder = Encoder::create(&sink, eo);
  EXPECT_TRUE(encoder.ok());
  Encoded out;
  for (const Mesh& f : frames) {
    FrameStats s;
    Status st = encoder->add_frame(f, &s);
    EXPECT_TRUE(st.ok()) << st.to_string();
    out.stats.push_back(s);
    out.reconstructions.push_back(encoder->last_decoded_state());
  }
  EXPECT_TRUE(encoder->finish().ok());
  out.bytes = sink.take();
  return out;
}

// Another sample set than the encoder's own check (60000 samples, seed 1).
double hausdorff_rel(const Mesh& original, const Mesh& decoded) {
  match::SamplingOptions sampling;
  sampling.samples = 50000;
  sampling.seed = 7;
  auto d =
      match::surface_distance(match::surface_from_arrays(original.positions, original.triangles),
                              match::surface_from_arrays(decoded.positions, decoded.triangles),
                              bounding_box(original).diagonal(), sampling);
  EXPECT_TRUE(d.ok());
  return d->hausdorff / bounding_box(original).diagonal();
}

// The share of the decoded frame's area on triangles that face away from the original surface
// (their normal against that of the original's closest triangle at their centroid): a fold of
// the seam, which stays manifold and within the bound but renders as a pleat, and which the
// next frame reuses. An original has none; session 14's seams left up to 3.9% on `blobs`.
double folded_area_share(const Mesh& original, const Mesh& decoded) {
  const match::Surface o = match::surface_from_arrays(original.positions, original.triangles);
  const match::Surface d = match::surface_from_arrays(decoded.positions, decoded.triangles);
  auto finder = match::ClosestPointFinder::build(o);
  EXPECT_TRUE(finder.ok());
  if (!finder.ok()) return 1.0;
  double total = 0.0, folded = 0.0;
  for (uint32_t f = 0; f < d.triangle_count(); ++f) {
    const match::Vec3 n = d.triangle_cross(f);
    total += 0.5 * n.norm();
    const match::Tri& t = d.triangles[f];
    const auto hit =
        finder->closest((d.positions[t[0]] + d.positions[t[1]] + d.positions[t[2]]) / 3.0);
    if (n.dot(o.triangle_cross(hit.triangle)) < 0) folded += 0.5 * n.norm();
  }
  return total > 0 ? folded / total : 0.0;
}

class PredictedStatic : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    frames_ = new std::vector<Mesh>(corpus_frames(corpus::Kind::kStatic, 5));
    // The default bound. A copy of the reference is up to 1.3-1.8e-3 of the diagonal from
    // each new frame (another tessellation); the fitted normal residuals bring it under.
    encoded_ = new Encoded(encode(*frames_, kMaxError));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete encoded_;
  }
  static inline const double kMaxError = PredictorOptions().max_error;
  static std::vector<Mesh>* frames_;
  static Encoded* encoded_;
};
std::vector<Mesh>* PredictedStatic::frames_ = nullptr;
Encoded* PredictedStatic::encoded_ = nullptr;

// A shape that is only re-tessellated is rebuilt from its reference: measured 4 of 4 frames
// predicted, each 1.8-3.2% of its keyframe, all of the area reused (4.8-9.0% and 99.3-100% before
// the fit's dead zone of session 13; 13-16% before the rate-distortion residuals and the format
// 1.2 residual coder).
TEST_F(PredictedStatic, PredictsAndSavesBytes) {
  uint32_t predicted = 0;
  for (const FrameStats& s : encoded_->stats)
    if (s.type == fmt::FrameType::kPredicted) {
      ++predicted;
      EXPECT_LT(s.bytes * 20, s.draco_bytes) << "frame " << s.index;
      EXPECT_GT(s.reused_area_fraction, 0.99) << "frame " << s.index;
    }
  EXPECT_GE(predicted, 3u);
}

// Whole components are reused by ICP from the identity: at least one frame needs no remainder
// and no seam at all, only the one patch's motion and its residuals.
TEST_F(PredictedStatic, WholeComponentReuseNeedsNoRemainder) {
  bool whole = false;
  for (const FrameStats& s : encoded_->stats)
    if (s.type == fmt::FrameType::kPredicted && s.remainder_bytes == 0) {
      whole = true;
      EXPECT_EQ(s.patches, 1u) << "frame " << s.index;
      EXPECT_EQ(s.decoded_vertices, encoded_->reconstructions[s.index - 1].mesh.vertex_count());
    }
  EXPECT_TRUE(whole);
}

TEST_F(PredictedStatic, DecoderReproducesTheEncodersReconstruction) {
  auto decoder = Decoder::open(std::make_unique<fmt::MemorySource>(encoded_->bytes));
  ASSERT_TRUE(decoder.ok()) << decoder.status().to_string();
  for (uint32_t i = 0; i < decoder->frame_count(); ++i) {
    auto frame = decoder->decode_frame_state(i);
    ASSERT_TRUE(frame.ok()) << frame.status().to_string();
    const DecodedFrame& e = encoded_->reconstructions[i];
    EXPECT_EQ(frame->mesh.positions, e.mesh.positions) << "frame " << i;
    EXPECT_EQ(frame->mesh.triangles, e.mesh.triangles) << "frame " << i;
    EXPECT_EQ(frame->vertex_ids, e.vertex_ids) << "frame " << i;
  }
}

TEST_F(PredictedStatic, SeamsAreClosedAndTheErrorBoundHolds) {
  for (size_t i = 0; i < frames_->size(); ++i) {
    const Mesh& decoded = encoded_->reconstructions[i].mesh;
    EXPECT_TRUE(test::every_edge_twice(decoded)) << "frame " << i;
    EXPECT_LE(hausdorff_rel((*frames_)[i], decoded), kMaxError) << "frame " << i;
  }
}

TEST_F(PredictedStatic, RandomAccessEqualsSequentialDecoding) {
  auto sequential = Decoder::open(std::make_unique<fmt::MemorySource>(encoded_->bytes));
  ASSERT_TRUE(sequential.ok());
  std::vector<Mesh> in_order;
  for (uint32_t i = 0; i < sequential->frame_count(); ++i)
    in_order.push_back(*sequential->decode_frame(i));
  for (uint32_t i : {4u, 1u, 3u, 0u, 2u}) {
    auto fresh = Decoder::open(std::make_unique<fmt::MemorySource>(encoded_->bytes));
    ASSERT_TRUE(fresh.ok());
    auto mesh = fresh->decode_frame(i);
    ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
    EXPECT_EQ(mesh->positions, in_order[i].positions) << "frame " << i;
    EXPECT_EQ(mesh->triangles, in_order[i].triangles) << "frame " << i;
  }
}

TEST_F(PredictedStatic, ReusedVerticesKeepTheirIds) {
  for (size_t i = 1; i < frames_->size(); ++i) {
    if (encoded_->stats[i].type != fmt::FrameType::kPredicted) continue;
    const DecodedFrame& prev = encoded_->reconstructions[i - 1];
    const DecodedFrame& cur = encoded_->reconstructions[i];
    std::unordered_set<uint32_t> seen;
    for (size_t v = 0; v < cur.mesh.vertex_count(); ++v) {
      EXPECT_TRUE(seen.insert(cur.vertex_ids[v]).second) << "id used twice in frame " << i;
      const uint32_t s = cur.source_vertex[v];
      if (s == DecodedFrame::kNoSource) {
        EXPECT_GE(cur.vertex_ids[v], prev.next_id);
      } else {
        ASSERT_LT(s, prev.mesh.vertex_count());
        EXPECT_EQ(cur.vertex_ids[v], prev.vertex_ids[s]);
      }
    }
  }
}

TEST_F(PredictedStatic, CorruptedPredictedFramesFailCleanly) {
  auto decoder = Decoder::open(std::make_unique<fmt::MemorySource>(encoded_->bytes));
  ASSERT_TRUE(decoder.ok());
  uint32_t target = 0;
  for (uint32_t i = 0; i < decoder->frame_count(); ++i)
    if (decoder->frames()[i].type == fmt::FrameType::kPredicted) target = i;
  ASSERT_GT(target, 0u);
  const fmt::FrameInfo info = decoder->frames()[target];
  DecoderOptions unchecked;
  unchecked.limits.verify_checksums = false;  // reach the payload parser behind the CRC
  const uint64_t stride = std::max<uint64_t>(1, info.size / 300);
  for (uint64_t at = info.offset + 8; at < info.offset + info.size - 4; at += stride) {
    std::vector<uint8_t> bad = encoded_->bytes;
    bad[size_t(at)] ^= 0x24;
    auto d = Decoder::open(std::make_unique<fmt::MemorySource>(bad), unchecked);
    if (!d.ok()) continue;
    auto frame = d->decode_frame(target);
    if (!frame.ok()) {
      const StatusCode c = frame.status().code();
      EXPECT_TRUE(c == StatusCode::kCorruptStream || c == StatusCode::kLimitExceeded)
          << frame.status().to_string();
    }
  }
  // With checksums on, any flipped payload byte is caught as corrupt.
  std::vector<uint8_t> bad = encoded_->bytes;
  bad[size_t(info.offset + info.size / 2)] ^= 0x01;
  auto d = Decoder::open(std::make_unique<fmt::MemorySource>(bad));
  ASSERT_TRUE(d.ok());
  auto frame = d->decode_frame(target);
  ASSERT_FALSE(frame.ok());
  EXPECT_EQ(frame.status().code(), StatusCode::kCorruptStream);
}

TEST(Predictor, DefaultBoundHoldsOnEveryFrame) {
  const std::vector<Mesh> frames = corpus_frames(corpus::Kind::kBlobs, 3);
  const Encoded e = encode(frames, PredictorOptions().max_error);
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_LE(hausdorff_rel(frames[i], e.reconstructions[i].mesh), PredictorOptions().max_error)
        << "frame " << i;
    // Deforming blobs need seams, whose fill folded over the reused region where its boundary
    // poked past the remainder (frame_predictor.cpp, reused_under_folds): 1.0% and 1.8% of
    // frames 1 and 2 faced away before session 15.
    EXPECT_LT(folded_area_share(frames[i], e.reconstructions[i].mesh), 1e-3) << "frame " << i;
  }
  EXPECT_EQ(e.stats[1].type, fmt::FrameType::kPredicted);
  // Where a decoded plan is over the bound the fit tightens its dead zone there (0.7 -> 0.4 of
  // the bound) before any reuse is dropped: frame 1 rebuilds 95.4% of its area from the
  // keyframe, against 88.8% with the loose dead zone everywhere (session 16).
  EXPECT_GT(e.stats[1].reused_area_fraction, 0.93);
  // The blobs deform, so they are reused as ICP regions; aligned one by one the regions slid
  // apart along the blobs and the triangles at their borders folded: frame 2 rebuilt 79.1% of
  // its area from frame 1 before the regions were made to agree at their borders (session 17).
  EXPECT_EQ(e.stats[2].type, fmt::FrameType::kPredicted);
  EXPECT_GT(e.stats[2].reused_area_fraction, 0.93);
}

// --predicted-limit: a predicted frame is written only below that fraction of its keyframe.
// The static frames' predicted forms are 1.8-3.2% of their keyframes: at 0.6 they are predicted;
// at 0.001 (8 bytes of a 7.8 KB keyframe, less than one patch record) every frame is a
// keyframe, and the report says the predicted form was too large.
TEST(Predictor, PredictedFramesAboveTheLimitBecomeKeyframes) {
  const std::vector<Mesh> frames = corpus_frames(corpus::Kind::kStatic, 3);
  const Encoded loose = encode(frames, PredictorOptions().max_error, 0.6);
  const Encoded strict = encode(frames, PredictorOptions().max_error, 0.001);
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(loose.stats[i].type, fmt::FrameType::kPredicted) << "frame " << i;
    EXPECT_EQ(strict.stats[i].type, fmt::FrameType::kKeyframe) << "frame " << i;
    EXPECT_TRUE(strict.stats[i].keyframe_reason == "smaller" ||
                strict.stats[i].keyframe_reason == "no reuse")
        << strict.stats[i].keyframe_reason;
  }
  EXPECT_LT(loose.bytes.size(), strict.bytes.size());
}

// tvmc-collision frame `index` predicted from a keyframe of frame index - 1, and decoded.
struct TvmcPrediction {
  DecodedFrame reference;  // the keyframe
  Mesh frame;
  PredictedFrame plan;
  std::vector<uint8_t> payload;
  DecodedFrame decoded;
  PredictorStats stats;
};

// Options that differ from the defaults in one setting.
PredictorOptions with_threads(int threads) {
  PredictorOptions o;
  o.match.threads = threads;
  return o;
}
PredictorOptions without_strip() {
  PredictorOptions o;
  o.coded_strip = false;
  return o;
}

// tvmc-collision frame `index` and its reference: frame index - 1 as a keyframe decodes it.
struct TvmcPair {
  DecodedFrame reference;
  Mesh frame;
};

void tvmc_pair_from_keyframe(const std::string& dir, int index, TvmcPair* out) {
  char name[32];
  std::snprintf(name, sizeof name, "mesh_%04d.obj", index - 1);
  auto previous = read_mesh(dir + name);
  std::snprintf(name, sizeof name, "mesh_%04d.obj", index);
  auto frame = read_mesh(dir + name);
  ASSERT_TRUE(previous.ok() && frame.ok());
  auto key = encode_keyframe(*previous, KeyframeSettings());
  ASSERT_TRUE(key.ok());
  auto key_mesh = decode_keyframe(*key);
  ASSERT_TRUE(key_mesh.ok());
  out->reference = keyframe_state(std::move(*key_mesh));
  out->frame = std::move(*frame);
}

void predict_tvmc_from_keyframe(const std::string& dir, int index, TvmcPrediction* out,
                                const PredictorOptions& options = {}) {
  TvmcPair pair;
  ASSERT_NO_FATAL_FAILURE(tvmc_pair_from_keyframe(dir, index, &pair));
  const KeyframeSettings settings;
  const DecodedFrame& reference = pair.reference;
  MatcherPredictor predictor(options);
  auto plan = predictor.predict(reference, pair.frame, settings, 0);
  ASSERT_TRUE(plan.ok()) << plan.status().to_string();
  ASSERT_TRUE(plan->has_value()) << "frame " << index << ": " << predictor.last_stats().failure;
  auto bytes = serialize_predicted_frame(**plan, reference.mesh);
  ASSERT_TRUE(bytes.ok());
  auto decoded =
      decode_predicted_frame(*bytes, reference, settings.quantization_bits, uint64_t(1) << 28);
  ASSERT_TRUE(decoded.ok()) << decoded.status().to_string();
  out->reference = std::move(pair.reference);
  out->frame = std::move(pair.frame);
  out->plan = std::move(**plan);
  out->payload = std::move(*bytes);
  out->decoded = std::move(*decoded);
  out->stats = predictor.last_stats();
}

// The largest distance from the decoded frame's seam and remainder triangles (those after its
// `reused` reused ones) to the new frame, each on a grid of 32 intervals per side: denser than
// the encoder's check, whose peaks between its grid points these triangles once hid (a strip
// triangle of tvmc-collision frame 26 was 1.10e-3 off at 0.425 of its long edge).
double seam_hausdorff_rel(const Mesh& original, const Mesh& decoded, uint32_t reused) {
  auto finder = match::ClosestPointFinder::build(
      match::surface_from_arrays(original.positions, original.triangles));
  EXPECT_TRUE(finder.ok());
  if (!finder.ok()) return 1.0;
  constexpr int kIntervals = 32;
  double largest = 0.0;
  for (size_t f = reused; f < decoded.triangle_count(); ++f) {
    const Triangle& t = decoded.triangles[f];
    auto corner = [&](int k) {
      const Vec3f& q = decoded.positions[t[size_t(k)]];
      return match::Vec3(q[0], q[1], q[2]);
    };
    const match::Vec3 a = corner(0), b = corner(1), c = corner(2);
    for (int i = 0; i <= kIntervals; ++i)
      for (int j = 0; i + j <= kIntervals; ++j)
        largest = std::max(largest, finder
                                        ->closest(a + (b - a) * (i / double(kIntervals)) +
                                                  (c - a) * (j / double(kIntervals)))
                                        .distance);
  }
  return largest / bounding_box(original).diagonal();
}

// The decoded frame is as closed and manifold as the (closed, manifold) input, within the bound.
void expect_closed_within_bound(const TvmcPrediction& p, int index) {
  EXPECT_TRUE(test::every_edge_twice(p.decoded.mesh)) << "frame " << index;
  // One fan per vertex, by the matcher's own manifold analysis (independent of the seam's).
  EXPECT_EQ(match::check_manifold(p.decoded.mesh.triangles, p.decoded.mesh.vertex_count())
                .nonmanifold_vertices,
            0u)
      << "frame " << index;
  EXPECT_LE(hausdorff_rel(p.frame, p.decoded.mesh), PredictorOptions().max_error)
      << "frame " << index;
  EXPECT_LE(seam_hausdorff_rel(p.frame, p.decoded.mesh, p.stats.reused_triangles),
            PredictorOptions().max_error)
      << "frame " << index;
  EXPECT_LT(folded_area_share(p.frame, p.decoded.mesh), 1e-3) << "frame " << index;
}

// tvmc-collision (two blobs that merge and part; every frame closed and manifold) frames whose
// seams used to fail from a keyframe reference ("the seam left irregular edges": remainder
// edges snapped onto both ends of a one-triangle neck of the reused region, or onto a reused
// boundary edge from the reused side). They are predicted now, and the decoded frame is as
// closed and manifold as the input, within the bound. (Frame 26 is planned by the broad
// far-place rule: the gentle one leaves it above the bound, frame_predictor.cpp far_fraction.)
TEST(Predictor, TvmcSeamsCloseWhereTheyUsedToFail) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  for (int index : {26, 57}) {
    TvmcPrediction p;
    ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, index, &p));
    EXPECT_GT(p.stats.seam_triangles, 0u) << "frame " << index;
    expect_closed_within_bound(p, index);
  }
}

// Seam refinement (frame_predictor.cpp, refine_seam): seam triangles across the curvature where
// tvmc-collision's blobs merged, with corners on the surface and middles off it, are split with
// new vertices on the surface. Found on frame 21 from a keyframe of frame 20 (middles up to 1.6%
// of the diagonal off; dropping reuse there moved the seam one vertex along and the frame stayed
// over the bound, a keyframe). Since session 15 drops the reuse under folded seams, frame 21's
// seam needs no split; frame 25's (from 24) still does. Either way the frame is predicted
// within the bound, closed and manifold. (Frame 21 also needs the planner's retry with the
// loose dead zone, session 16: the tight fit's plans leave seams that cannot be closed.)
TEST(Predictor, SeamTrianglesOffTheSurfaceAreSplit) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  for (int index : {21, 25}) {
    TvmcPrediction p;
    ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, index, &p));
    if (index == 25) {
      EXPECT_GT(p.stats.seam_splits, 0u);
    }
    expect_closed_within_bound(p, index);
  }
}

// Regions the decoder can cut (format 1.7): where a deforming component is reused as ICP
// regions, the plan's labels are exactly the flood from its seeds over the reused triangles
// (codec/region_flood.h), so they can be coded as the seeds and the reuse mask, in under 60%
// of the bytes of their neighbour coding. tvmc-collision frame 26 from a keyframe of 25: ten
// or more regions.
TEST(Predictor, RegionLabelsAreTheFloodFromThePlansSeeds) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction p;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 26, &p));
  const Mesh& ref = p.reference.mesh;
  const PredictedFrame& f = p.plan;
  EXPECT_EQ(p.stats.source, std::string("components"));
  ASSERT_GE(f.patches.size(), 10u);
  ASSERT_GE(f.seeds.size(), f.patches.size() / 2);
  std::vector<uint32_t> reused(f.labels.size());  // what the decoder knows: the mask
  for (size_t t = 0; t < f.labels.size(); ++t) reused[t] = f.labels[t] != 0;
  size_t unreached = 1;
  EXPECT_EQ(flood_labels(ref.triangles, ref.vertex_count(), reused, f.seeds, &unreached), f.labels);
  EXPECT_EQ(unreached, 0u);
  const auto flood = encode_flood_labels(ref.triangles, ref.vertex_count(), f.labels, f.seeds);
  ASSERT_TRUE(flood.has_value());
  const std::vector<uint8_t> neighbours =
      encode_context_labels(ref.triangles, f.labels, uint32_t(f.patches.size()));
  EXPECT_LT(10 * flood->size(), 6 * neighbours.size());  // 162 against 322 bytes here
  auto parsed = parse_predicted_frame(p.payload, ref, uint64_t(1) << 28);
  ASSERT_TRUE(parsed.ok()) << parsed.status().to_string();
  EXPECT_EQ(parsed->labels, f.labels);
}

// A plan whose fold fixes run out does not keep the folds the last fix uncovered: the reuse
// around them goes as around any seam that cannot be closed. tvmc-collision frame 25 from a
// keyframe of 24 takes 33 fixes; allowed 24, it decoded with 0.11% of its area facing away
// until session 18 (the test's bound 0.1%), and now gives up reuse there instead.
TEST(Predictor, FoldsLeftWhenTheFixesRunOutAreNotKept) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction p;
  PredictorOptions options;
  options.max_fold_fixes = 24;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 25, &p, options));
  EXPECT_GT(p.stats.reused_triangles, 0u);
  expect_closed_within_bound(p, 25);
}

// The vertices of vector-coded patches are fitted to the new frame like the others (session
// 20; frame_predictor.cpp fit_offsets): tvmc-collision frame 25 from a keyframe of frame 24,
// where a region of the squashed blob codes vectors, was a keyframe until then (its plan was
// larger than the frame's own keyframe, 6,299 bytes); now it is predicted in 2,677 bytes with
// rigid images only, within the bound, closed and manifold.
TEST(Predictor, VectorCodedVerticesAreFittedToo) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  PredictorOptions rigid;
  rigid.deformed_reuse = false;
  rigid.reuse_splits = false;  // with splits this frame's plan codes no vector patch
  TvmcPrediction p;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 25, &p, rigid));
  auto key = encode_keyframe(p.frame, KeyframeSettings());
  ASSERT_TRUE(key.ok());
  EXPECT_TRUE(std::any_of(p.plan.patches.begin(), p.plan.patches.end(),
                          [](const PatchMotion& m) { return m.mode == ResidualMode::kVector; }));
  EXPECT_LT(p.payload.size(), key->size() / 2);
  expect_closed_within_bound(p, 25);
}

// Splits inside the reuse (format 1.8, codec/reuse_split.h): where the decoded frame stays more
// than the bound off the new frame inside the reused region (the new surface bends between the
// reused vertices), the plan splits reused edges and triangles with vertices on the new frame
// instead of dropping the reuse there. tvmc-collision frame 43 from a keyframe of frame 42:
// 1,740 bytes with 19 splits against 2,147 without (`mcenc --no-splits`, session 22). Within
// the bound, closed and manifold either way.
TEST(Predictor, SplitsTheReuseWhereItStaysOffTheNewFrame) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  PredictorOptions no_splits;
  no_splits.reuse_splits = false;
  TvmcPrediction with, without;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 43, &with));
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 43, &without, no_splits));
  EXPECT_GT(with.plan.splits.size(), 0u);
  EXPECT_EQ(with.stats.reuse_splits, with.plan.splits.size());
  EXPECT_TRUE(without.plan.splits.empty());
  EXPECT_LT(with.payload.size() * 10, without.payload.size() * 9);
  // Each split adds a vertex to the reused region: as many vertices with no source as the
  // remainder's and the splits'.
  size_t fresh = 0;
  for (uint32_t s : with.decoded.source_vertex) fresh += s == DecodedFrame::kNoSource;
  EXPECT_GE(fresh, with.plan.splits.size());
  expect_closed_within_bound(with, 43);
  expect_closed_within_bound(without, 43);
}

// Where a component deforms and its regions' rigid images leave a remainder, the component is
// planned again with the images of its non-rigid fit (matcher/nonrigid_fit.h), and the smaller
// payload wins: tvmc-collision frame 42 from a keyframe of frame 41 (the blob squashed on the
// slab), 2577 bytes against 3510 for the best plan without the fit (the matcher's; measured in
// session 20). Within the bound, closed and manifold either way.
TEST(Predictor, DeformedComponentsWhereTheirPlanIsSmaller) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  // Without splits (format 1.8) on both sides: with them the rigid plan of this frame is as
  // small as the deformed one (2,038 bytes each, session 22).
  PredictorOptions deformed, rigid;
  deformed.reuse_splits = rigid.reuse_splits = false;
  rigid.deformed_reuse = false;
  TvmcPrediction with, without;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 42, &with, deformed));
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 42, &without, rigid));
  EXPECT_EQ(with.stats.source, "deformed components");
  EXPECT_NE(without.stats.source, "deformed components");
  EXPECT_LT(with.payload.size() * 5, without.payload.size() * 4);
  expect_closed_within_bound(with, 42);
  expect_closed_within_bound(without, 42);
}

// The remainder's seam vertices are welded by position (format 1.3), not by the weld
// attribute: the encoder's check of the decoder's weld rule passes on this seam. (tvmc-collision
// frame 45 from a keyframe of frame 44; the static corpus frames reuse their whole reference
// since session 13 and have no remainder.)
TEST(Predictor, RemaindersAreWeldedByPosition) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction p;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 45, &p));
  ASSERT_FALSE(p.payload.empty());
  EXPECT_EQ(p.payload[0] & 0x02, 0x02);
  auto frame = parse_predicted_frame(p.payload, p.reference.mesh, uint64_t(1) << 28);
  ASSERT_TRUE(frame.ok()) << frame.status().to_string();
  EXPECT_FALSE(frame->remainder.empty());
  EXPECT_GT(frame->weld_radius, 0u);
  EXPECT_LE(frame->weld_radius, kMaxWeldRadius);
  expect_closed_within_bound(p, 45);
}

// Format 1.4: the seam's fill triangles (all corners reused) are not coded; the decoder cuts
// them by the fill rule (codec/seam_fill.h). tvmc-collision frame 45 from a keyframe of frame
// 44 has a seam with a fill: its payload sets Flags bit 2, and decodes closed and within the
// bound; the same plan with the bit cleared decodes with holes where the fill goes, so the
// fill is in no coded triangle. (Without the coded strip, so that the payload has no strip.)
TEST(Predictor, SeamFillIsLeftToTheDecoder) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction p;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 45, &p, without_strip()));
  EXPECT_EQ(p.stats.strip_triangles, 0u);
  EXPECT_TRUE(p.stats.derived_fill);
  ASSERT_FALSE(p.payload.empty());
  EXPECT_EQ(p.payload[0] & 0x0c, 0x04);  // a derived fill, no strip
  EXPECT_GE(predicted_payload_minor(p.payload), kMinorDerivedFill);
  expect_closed_within_bound(p, 45);
  auto frame = parse_predicted_frame(p.payload, p.reference.mesh, uint64_t(1) << 28);
  ASSERT_TRUE(frame.ok()) << frame.status().to_string();
  ASSERT_TRUE(frame->derived_fill);
  frame->derived_fill = false;
  auto holes = reconstruct_predicted(p.reference, *frame, KeyframeSettings().quantization_bits,
                                     uint64_t(1) << 28);
  ASSERT_TRUE(holes.ok()) << holes.status().to_string();
  EXPECT_LT(holes->mesh.triangle_count(), p.decoded.mesh.triangle_count());
  EXPECT_FALSE(test::every_edge_twice(holes->mesh));
}

// Format 1.5: the remainder triangles that touch the reused region are coded as a strip of
// references to decoded vertices (codec/seam_strip.h), so their welded points leave the Draco
// remainder. tvmc-collision frame 45 from a keyframe of frame 44: the payload sets Flags bit 3,
// decodes closed, manifold and within the bound, and is smaller than the same frame planned
// without the strip; the strip triangles are in the decoded frame and in no Draco triangle
// (without them the decoded frame is open).
TEST(Predictor, SeamStripIsCodedAgainstDecodedVertices) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction with, without;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 45, &with));
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 45, &without, without_strip()));
  EXPECT_GT(with.stats.strip_triangles, 0u);
  ASSERT_FALSE(with.payload.empty());
  EXPECT_EQ(with.payload[0] & 0x08, 0x08);
  EXPECT_GE(predicted_payload_minor(with.payload), kMinorCodedStrip);
  ASSERT_FALSE(without.payload.empty());
  EXPECT_EQ(without.payload[0] & 0x0c, 0x04);  // a derived fill, no strip
  EXPECT_LT(with.payload.size(), without.payload.size());
  expect_closed_within_bound(with, 45);
  auto frame = parse_predicted_frame(with.payload, with.reference.mesh, uint64_t(1) << 28);
  ASSERT_TRUE(frame.ok()) << frame.status().to_string();
  EXPECT_EQ(frame->strip_triangles, with.stats.strip_triangles);
  frame->strip_triangles = 0;
  frame->strip.clear();
  frame->derived_fill = false;
  auto open = reconstruct_predicted(with.reference, *frame, KeyframeSettings().quantization_bits,
                                    uint64_t(1) << 28);
  ASSERT_TRUE(open.ok()) << open.status().to_string();
  EXPECT_FALSE(test::every_edge_twice(open->mesh));
  // A decoder of format 1.4 stops on it; in a stream that says 1.4 it is corrupt.
  EXPECT_EQ(check_payload_flags(with.payload[0], 5, 4).code(), StatusCode::kUnsupportedVersion);
  EXPECT_EQ(parse_predicted_frame(with.payload, with.reference.mesh, uint64_t(1) << 28, 4)
                .status()
                .code(),
            StatusCode::kCorruptStream);
}

// The planner's closest-point queries run in parallel (matcher threads, 0: all cores); the
// payload is the same to the byte on one thread and on several, so a stream does not depend
// on the machine that encoded it. Frame 25 exercises the fit, the seam, its splits and the
// checks (frame 21 did until session 15, whose seam no longer needs a split).
TEST(Predictor, PayloadDoesNotDependOnTheThreadCount) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPrediction one, three;
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 25, &one, with_threads(1)));
  ASSERT_NO_FATAL_FAILURE(predict_tvmc_from_keyframe(dir, 25, &three, with_threads(3)));
  EXPECT_GT(one.stats.seam_splits, 0u);
  EXPECT_EQ(one.payload, three.payload);
}

// Rate-distortion residuals (PredictorOptions::residual_slack): a residual the fit moved may be
// any integer within the slack of its fitted offset, and the one equal to the decoder's
// prediction costs least. On tvmc-collision frame 45 from a keyframe of frame 44 the default
// slack leaves more residuals equal to their prediction than rounding does (2,187 against 2,149
// when written), and the decoded frame stays within the bound. (Since the fit's dead zone,
// session 13, that no longer makes the frame much smaller: 1,912 against 1,925 bytes here, and
// on frame 21 5,295 against 5,271; spec/MATCHING.md "Dead zone".)
TEST(Predictor, ResidualSlackMovesResidualsOntoTheirPredictionWithinTheBound) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPair pair;
  ASSERT_NO_FATAL_FAILURE(tvmc_pair_from_keyframe(dir, 45, &pair));
  const KeyframeSettings settings;
  const DecodedFrame& reference = pair.reference;
  const Mesh* next = &pair.frame;
  auto at_prediction = [&](double slack) -> size_t {  // residuals equal to their prediction
    PredictorOptions po;
    po.residual_slack = slack;
    MatcherPredictor predictor(po);
    auto plan = predictor.predict(reference, *next, settings, 0);
    EXPECT_TRUE(plan.ok() && plan->has_value()) << "slack " << slack;
    if (!plan.ok() || !plan->has_value()) return 0;
    const PredictedFrame& f = **plan;
    auto bytes = serialize_predicted_frame(f, reference.mesh);
    EXPECT_TRUE(bytes.ok());
    if (!bytes.ok()) return 0;
    auto decoded =
        decode_predicted_frame(*bytes, reference, settings.quantization_bits, uint64_t(1) << 28);
    EXPECT_TRUE(decoded.ok());
    if (!decoded.ok()) return 0;
    EXPECT_LE(hausdorff_rel(*next, decoded->mesh), po.max_error) << "slack " << slack;
    size_t count = 0;
    const ResidualPrediction prediction(reference.mesh, f.labels, f.patches);
    const size_t n = reuse_layout(reference.mesh, f.labels).vertices.size();
    for (uint32_t i = 0; i < uint32_t(n); ++i)
      for (int c = 0; c < prediction.count(i); ++c)
        count +=
            f.residuals[prediction.first(i) + uint32_t(c)] == prediction.predict(f.residuals, i, c);
    return count;
  };
  EXPECT_GT(at_prediction(PredictorOptions().residual_slack), at_prediction(0.5));
}

// The encoder passes its keyframe's size: once the plan's remainder alone is that large (it only
// grows over the rounds) the predictor gives up, as the encoder would not use the frame, instead
// of planning further rounds, and says why.
TEST(Predictor, GivesUpOnceTheRemainderIsAsLargeAsTheKeyframe) {
  const std::vector<Mesh> frames = corpus_frames(corpus::Kind::kStatic, 5);
  const KeyframeSettings settings;
  for (size_t k = 0; k + 1 < frames.size(); ++k) {
    auto key = encode_keyframe(frames[k], settings);
    ASSERT_TRUE(key.ok());
    auto key_mesh = decode_keyframe(*key);
    ASSERT_TRUE(key_mesh.ok());
    const DecodedFrame reference = keyframe_state(std::move(*key_mesh));
    // Without splits (format 1.8) some pair leaves a remainder; with them, none does.
    PredictorOptions no_splits;
    no_splits.reuse_splits = false;
    MatcherPredictor unlimited(no_splits);
    auto plan = unlimited.predict(reference, frames[k + 1], settings, 0);
    ASSERT_TRUE(plan.ok() && plan->has_value()) << "frame " << k + 1;
    const size_t remainder = (*plan)->remainder.size();
    if (remainder == 0) continue;  // nothing to test on a frame reused whole

    MatcherPredictor limited(no_splits);
    auto none = limited.predict(reference, frames[k + 1], settings, remainder);
    ASSERT_TRUE(none.ok());
    EXPECT_FALSE(none->has_value());
    EXPECT_NE(limited.last_stats().failure.find("keyframe"), std::string::npos)
        << limited.last_stats().failure;
    return;
  }
  FAIL() << "no frame pair of the static corpus left a remainder";
}

// When both sources fail, the report says why for each: tvmc-collision frame 20 from a
// keyframe of frame 19 (the blobs meet), at the encoder's limit of 0.6x the frame's keyframe.
// The matcher's plan stops on the remainder; the components' plan did too until session 22,
// and since reuse splits its seam is not closed within the rounds.
TEST(Predictor, ReportsWhyEachSourceFailed) {
  const std::string dir = std::string(MC_SHARED_DIR) + "/corpus/real/tvmc-collision/";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is not there";
  TvmcPair pair;
  ASSERT_NO_FATAL_FAILURE(tvmc_pair_from_keyframe(dir, 20, &pair));
  const KeyframeSettings settings;
  const DecodedFrame& reference = pair.reference;
  const Mesh* frame = &pair.frame;
  auto own_key = encode_keyframe(*frame, settings);
  ASSERT_TRUE(own_key.ok());
  MatcherPredictor predictor;
  const uint64_t limit = uint64_t(std::ceil(0.6 * double(own_key->size())));
  auto plan = predictor.predict(reference, *frame, settings, limit);
  ASSERT_TRUE(plan.ok()) << plan.status().to_string();
  ASSERT_FALSE(plan->has_value());
  const PredictorStats& stats = predictor.last_stats();
  EXPECT_EQ(stats.source, "matcher");
  EXPECT_FALSE(stats.failure.empty());
  EXPECT_FALSE(stats.component_failure.empty());
  EXPECT_NE(stats.failure, stats.component_failure);
}

}  // namespace
}  // namespace mc
