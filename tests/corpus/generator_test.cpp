// Tests of corpus/generator, fields and extract: every kind gives closed, outward oriented
// manifolds whose connectivity changes every frame; blobs and splash change their component
// counts, the torus keeps genus 1; static frames lie on one surface and rigid frames on the
// moved rest surface given by their transforms; output bytes do not depend on threads; the
// committed demo sequence is exactly what the generator writes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "corpus/extract.h"
#include "corpus/generator.h"
#include "matcher/manifold.h"

namespace mc::corpus {
namespace {

constexpr Kind kAllKinds[] = {Kind::kStatic, Kind::kRigid, Kind::kBlobs,
                              Kind::kSplash, Kind::kTorus, Kind::kCube};

std::vector<Mesh> generate(Kind kind, uint32_t frames, uint32_t resolution, uint64_t seed = 1) {
  GeneratorOptions o;
  o.kind = kind;
  o.resolution = resolution;
  o.seed = seed;
  std::vector<Mesh> out;
  for (uint32_t f = 0; f < frames; ++f) {
    StatusOr<GeneratedFrame> frame = generate_frame(o, f);
    EXPECT_TRUE(frame.ok()) << frame.status().to_string();
    if (!frame.ok()) break;
    out.push_back(std::move(frame->mesh));
  }
  return out;
}

match::ManifoldReport report(const Mesh& m) {
  return match::check_manifold(m.triangles, m.vertex_count());
}

double signed_volume(const Mesh& m) {
  double v = 0;
  for (const Triangle& t : m.triangles) {
    const Eigen::Vector3d a(m.positions[t[0]][0], m.positions[t[0]][1], m.positions[t[0]][2]);
    const Eigen::Vector3d b(m.positions[t[1]][0], m.positions[t[1]][1], m.positions[t[1]][2]);
    const Eigen::Vector3d c(m.positions[t[2]][0], m.positions[t[2]][1], m.positions[t[2]][2]);
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

Eigen::Vector3d vec(const Vec3f& p) { return {p[0], p[1], p[2]}; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class EveryKind : public ::testing::TestWithParam<Kind> {};

TEST_P(EveryKind, FramesAreClosedOrientedManifoldsWithChangingConnectivity) {
  const std::vector<Mesh> frames = generate(GetParam(), 6, 32);
  ASSERT_EQ(frames.size(), 6u);
  for (size_t f = 0; f < frames.size(); ++f) {
    const match::ManifoldReport r = report(frames[f]);
    EXPECT_TRUE(r.is_closed_manifold()) << "frame " << f;
    EXPECT_EQ(r.skipped_triangles, 0u) << "frame " << f;
    EXPECT_EQ(r.vertices, frames[f].vertex_count()) << "unused vertices in frame " << f;
    EXPECT_GT(signed_volume(frames[f]), 0.0) << "inward normals in frame " << f;
    EXPECT_GT(frames[f].vertex_count(), 500u);
    if (f > 0) {
      EXPECT_NE(frames[f].triangles, frames[f - 1].triangles) << "frame " << f;
    }
  }
}

TEST_P(EveryKind, BytesDoNotDependOnThreadsOrRuns) {
  const std::vector<Mesh> parallel = generate(GetParam(), 2, 40);
  std::vector<Mesh> serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = generate(GetParam(), 2, 40);
  }
  ASSERT_EQ(parallel.size(), serial.size());
  for (size_t f = 0; f < serial.size(); ++f) {
    EXPECT_EQ(obj_text(parallel[f]), obj_text(serial[f]));
    EXPECT_EQ(ply_bytes(parallel[f]), ply_bytes(serial[f]));
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, EveryKind, ::testing::ValuesIn(kAllKinds),
                         [](const ::testing::TestParamInfo<Kind>& p) { return std::string(kind_name(p.param)); });

std::vector<uint32_t> component_counts(Kind kind, uint32_t frames) {
  std::vector<uint32_t> counts;
  for (const Mesh& m : generate(kind, frames, 28)) counts.push_back(report(m).components);
  return counts;
}

TEST(Corpus, BlobsMergeAndSplit) {
  const std::vector<uint32_t> c = component_counts(Kind::kBlobs, 30);
  const std::set<uint32_t> distinct(c.begin(), c.end());
  EXPECT_GE(distinct.size(), 2u);
  int changes = 0;
  for (size_t f = 1; f < c.size(); ++f) changes += c[f] != c[f - 1];
  EXPECT_GE(changes, 2) << "expected a merge and a split";
}

TEST(Corpus, SplashDropletsLeaveAndFallBack) {
  const std::vector<uint32_t> c = component_counts(Kind::kSplash, 30);
  EXPECT_EQ(c.front(), 1u);  // the pool alone
  EXPECT_GE(*std::max_element(c.begin(), c.end()), 2u);
  int rejoins = 0;
  for (size_t f = 1; f < c.size(); ++f) rejoins += c[f] < c[f - 1];
  EXPECT_GE(rejoins, 1) << "no droplet fell back";
}

TEST(Corpus, TorusKeepsGenusOne) {
  for (const Mesh& m : generate(Kind::kTorus, 8, 32)) {
    const match::ManifoldReport r = report(m);
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.euler_characteristic, 0);
  }
}

// Largest |field(p)| over the vertices, in voxels of the given resolution.
double max_field_in_voxels(const Mesh& m, const ScalarField& field, uint32_t resolution) {
  double worst = 0;
  for (const Vec3f& p : m.positions) worst = std::max(worst, std::abs(field(vec(p))));
  return worst / (2.0 / resolution);
}

TEST(Corpus, StaticIsPureRetriangulationOfOneSurface) {
  const ScalarField rest = frame_field(Kind::kStatic, 1, 0).field;
  const std::vector<Mesh> frames = generate(Kind::kStatic, 5, 32);
  for (size_t f = 0; f < frames.size(); ++f) {
    EXPECT_LT(max_field_in_voxels(frames[f], rest, 32), 0.5) << "frame " << f;
    EXPECT_NE(frame_field(Kind::kStatic, 1, uint32_t(f)).grid_jitter,
              frame_field(Kind::kStatic, 1, uint32_t(f) + 1).grid_jitter);
  }
}

TEST(Corpus, RigidTransformsMapFramesOntoTheRestShape) {
  for (Kind kind : {Kind::kRigid, Kind::kCube}) {
    const FrameField first = frame_field(kind, 3, 0);
    ASSERT_TRUE(first.transform.has_value());
    EXPECT_TRUE(first.transform->rotation.isIdentity(1e-12));
    EXPECT_TRUE(first.transform->translation.isZero(1e-12));
    GeneratorOptions o;
    o.kind = kind;
    o.seed = 3;
    o.resolution = 32;
    for (uint32_t f : {5u, 17u, 29u}) {
      StatusOr<GeneratedFrame> frame = generate_frame(o, f);
      ASSERT_TRUE(frame.ok()) << frame.status().to_string();
      ASSERT_TRUE(frame->transform.has_value());
      const Eigen::Matrix3d& r = frame->transform->rotation;
      EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
      EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
      EXPECT_FALSE(r.isIdentity(1e-3)) << "frame " << f << " did not move";
      Mesh back = frame->mesh;  // p_ref = R^T (p - t)
      for (Vec3f& p : back.positions) {
        const Eigen::Vector3d q = r.transpose() * (vec(p) - frame->transform->translation);
        p = {float(q.x()), float(q.y()), float(q.z())};
      }
      EXPECT_LT(max_field_in_voxels(back, first.field, 32), 0.5) << kind_name(kind) << f;
    }
  }
}

TEST(Corpus, WritesNamedFramesAndTransforms) {
  const std::string dir = ::testing::TempDir() + "/mccorpus_cube";
  std::filesystem::remove_all(dir);
  GeneratorOptions o;
  o.kind = Kind::kCube;
  o.frames = 3;
  o.resolution = 20;
  o.format = FileFormat::kPly;
  ASSERT_TRUE(write_sequence(o, dir).ok());
  for (uint32_t f = 0; f < 3; ++f) {
    StatusOr<GeneratedFrame> frame = generate_frame(o, f);
    ASSERT_TRUE(frame.ok());
    const std::vector<uint8_t> expected = ply_bytes(frame->mesh);
    const std::string got = read_text(dir + "/" + frame_file_name(f, FileFormat::kPly));
    EXPECT_EQ(std::vector<uint8_t>(got.begin(), got.end()), expected);
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/frame_0003.ply"));
  const std::string json = read_text(dir + "/transforms.json");
  EXPECT_NE(json.find("\"reference_frame\": 0"), std::string::npos);
  EXPECT_NE(json.find("\"frame\": 2"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sequence.json"));
}

TEST(Corpus, ObjTextRoundTripsExactly) {
  const std::vector<Mesh> frames = generate(Kind::kBlobs, 1, 24);
  ASSERT_EQ(frames.size(), 1u);
  const std::string text = obj_text(frames[0]);
  std::istringstream in(text);
  std::string tag;
  size_t v = 0, t = 0;
  while (in >> tag) {
    if (tag == "v") {
      for (int a = 0; a < 3; ++a) {
        std::string s;
        in >> s;
        float x = 0;
        std::from_chars(s.data(), s.data() + s.size(), x);
        EXPECT_EQ(x, frames[0].positions[v][size_t(a)]);
      }
      ++v;
    } else {
      ASSERT_EQ(tag, "f");
      uint32_t a = 0, b = 0, c = 0;
      in >> a >> b >> c;
      EXPECT_EQ(frames[0].triangles[t], (Triangle{a - 1, b - 1, c - 1}));
      ++t;
    }
  }
  EXPECT_EQ(v, frames[0].vertex_count());
  EXPECT_EQ(t, frames[0].triangle_count());
}

TEST(Corpus, RejectsBadOptions) {
  GeneratorOptions o;
  o.resolution = kMaxResolution + 1;
  EXPECT_EQ(generate_frame(o, 0).status().code(), StatusCode::kInvalidArgument);
  o.resolution = 32;
  o.frames = 0;
  EXPECT_EQ(write_sequence(o, ::testing::TempDir() + "/mccorpus_none").code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(parse_kind("jelly").status().code(), StatusCode::kInvalidArgument);
  ExtractOptions e;
  EXPECT_FALSE(extract_surface([](const Eigen::Vector3d&) { return -1.0; }, e).ok());
  EXPECT_FALSE(extract_surface([](const Eigen::Vector3d&) { return 1.0; }, e).ok());
  e.jitter = Eigen::Vector3d(0, 1.0, 0);
  EXPECT_EQ(extract_surface([](const Eigen::Vector3d& p) { return p.norm() - 0.5; }, e)
                .status()
                .code(),
            StatusCode::kInvalidArgument);
}

// The committed demo sequence (corpus/sequences/blobs) is byte for byte what the generator
// writes with the parameters in its sequence.json: regenerating it changes nothing.
TEST(Corpus, CommittedDemoSequenceMatchesGenerator) {
  const std::string dir = std::string(MC_SOURCE_DIR) + "/corpus/sequences/blobs";
  const std::string meta = read_text(dir + "/sequence.json");
  ASSERT_FALSE(meta.empty()) << "missing " << dir;
  GeneratorOptions o;
  o.kind = Kind::kBlobs;
  o.frames = 30;
  o.resolution = 32;
  o.seed = 1;
  EXPECT_NE(meta.find("\"resolution\": 32"), std::string::npos);
  EXPECT_NE(meta.find("\"frames\": 30"), std::string::npos);
  for (uint32_t f : {0u, 13u, 29u}) {
    StatusOr<GeneratedFrame> frame = generate_frame(o, f);
    ASSERT_TRUE(frame.ok());
    EXPECT_EQ(read_text(dir + "/" + frame_file_name(f, FileFormat::kObj)), obj_text(frame->mesh))
        << "frame " << f;
  }
}

}  // namespace
}  // namespace mc::corpus
