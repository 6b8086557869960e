// Tests of the OBJ reader and writer (codec/obj_io.cpp): every index form, relative indices,
// polygons, CRLF, continuations, ignored statements, malformed input naming file:line, the
// real corpus frames, and write -> read round trips.
#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

constexpr std::string_view kQuadVerts =
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 1 0\n"
    "v 0 1 0\n";

Mesh read_ok(std::string_view text, ReadReport* report = nullptr) {
  StatusOr<Mesh> m = read_obj_text(text, "t.obj", report);
  EXPECT_TRUE(m.ok()) << m.status().to_string();
  return m.ok() ? std::move(m).value() : Mesh{};
}

Status read_error(std::string_view text) {
  StatusOr<Mesh> m = read_obj_text(text, "bad.obj");
  EXPECT_FALSE(m.ok());
  return m.ok() ? Status::ok_status() : m.status();
}

TEST(ObjReader, ReadsTrianglesWithPlainIndices) {
  const Mesh m = read_ok(std::string(kQuadVerts) + "f 1 2 3\nf 1 3 4\n");
  ASSERT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.positions[2], (Vec3f{1, 1, 0}));
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
}

TEST(ObjReader, AcceptsEveryIndexForm) {
  const std::string head = std::string(kQuadVerts) + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n";
  for (const char* face : {"f 1 2 3\n", "f 1/1 2/2 3/3\n", "f 1//1 2//1 3//1\n",
                           "f 1/1/1 2/2/1 3/3/1\n"}) {
    ReadReport report;
    const Mesh m = read_ok(head + face, &report);
    ASSERT_EQ(m.triangle_count(), 1u) << face;
    EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2})) << face;
    EXPECT_EQ(report.dropped_texcoords, 3u);
    EXPECT_EQ(report.dropped_normals, 1u);
  }
}

TEST(ObjReader, ResolvesNegativeIndicesAgainstVerticesSoFar) {
  const Mesh m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -1 -2\n");
  ASSERT_EQ(m.triangle_count(), 2u);
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Triangle{0, 3, 2}));
}

TEST(ObjReader, FanTriangulatesPolygons) {
  ReadReport report;
  const Mesh m = read_ok("v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\nf 1 2 3 4\n",
                         &report);
  ASSERT_EQ(m.triangle_count(), 5u);
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(m.triangles[2], (Triangle{0, 3, 4}));
  EXPECT_EQ(m.triangles[4], (Triangle{0, 2, 3}));
  EXPECT_EQ(report.polygons_triangulated, 2u);
}

TEST(ObjReader, HandlesCrlfCommentsContinuationsAndIgnoredStatements) {
  ReadReport report;
  const Mesh m = read_ok(
      "# header\r\nmtllib a.mtl\r\no thing\r\ng group\r\ns 1\r\nusemtl red\r\n"
      "v 0 0 0 # trailing comment\r\nv 1 \\\r\n 0 0\r\n\tv 0 1 0\r\n"
      "f 1 2 \\\n3\r\nv 0 0 1 1 0 0\r\n",
      &report);
  ASSERT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.positions[1], (Vec3f{1, 0, 0}));
  ASSERT_EQ(m.triangle_count(), 1u);
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(report.skipped_lines, 0u);
  EXPECT_EQ(report.dropped_colors, 1u);
}

TEST(ObjReader, CountsUnknownStatementsAsSkippedWithWarnings) {
  ReadReport report;
  const Mesh m = read_ok(std::string(kQuadVerts) + "l 1 2\nfoo bar\nf 1 2 3\n", &report);
  EXPECT_EQ(m.triangle_count(), 1u);
  EXPECT_EQ(report.skipped_lines, 2u);
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_NE(report.warnings[0].find("t.obj:5"), std::string::npos) << report.warnings[0];
}

TEST(ObjReader, KeepsAtMostACappedNumberOfWarnings) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += "weird\n";
  ReadReport report;
  read_ok(text, &report);
  EXPECT_EQ(report.skipped_lines, 1000u);
  EXPECT_LE(report.warnings.size(), 33u);
}

TEST(ObjReader, ReadsSubnormalAndSignedNumbers) {
  const Mesh m = read_ok("v +1.5 -2e-3 1e-45\nv 1e-50 -0 3.4028235e38\n");
  ASSERT_EQ(m.vertex_count(), 2u);
  EXPECT_EQ(m.positions[0][0], 1.5f);
  EXPECT_EQ(m.positions[0][1], -2e-3f);
  EXPECT_GT(m.positions[0][2], 0.0f);
  EXPECT_EQ(m.positions[1][0], 0.0f);
  EXPECT_EQ(m.positions[1][2], 3.4028235e38f);
}

TEST(ObjReader, MalformedInputNamesFileAndLine) {
  struct Case {
    std::string text;
    std::string where;
    std::string what;
  };
  const std::string v = std::string(kQuadVerts);  // lines 1-4
  const Case cases[] = {
      {v + "f 1 2 9\n", "bad.obj:5:", "out of range"},
      {v + "f 1 2 -5\n", "bad.obj:5:", "out of range"},
      {v + "f 0 1 2\n", "bad.obj:5:", "index 0"},
      {v + "\nf 1 2\n", "bad.obj:6:", "fewer than 3"},
      {v + "f 1 2 x\n", "bad.obj:5:", "malformed"},
      {v + "f 1/ 2 3\n", "bad.obj:5:", "malformed"},
      {"v 1 2\n", "bad.obj:1:", "malformed"},
      {"v 1 2 3abc\n", "bad.obj:1:", "malformed"},
      {"v 1,5 2 3\n", "bad.obj:1:", "malformed"},
      {"# c\nv nan 0 0\n", "bad.obj:2:", "non-finite"},
      {"v 0 inf 0\n", "bad.obj:1:", "non-finite"},
      {"v 0 0 1e39\n", "bad.obj:1:", "non-finite"},
      {"v 0 0 0\r\nv 1 \\\r\n 0 0\r\nv x 0 0\r\n", "bad.obj:4:", "malformed"},
  };
  for (const Case& c : cases) {
    const Status s = read_error(c.text);
    EXPECT_EQ(s.code(), StatusCode::kBadInput) << c.text;
    EXPECT_NE(s.message().find(c.where), std::string::npos) << c.text << " -> " << s.message();
    EXPECT_NE(s.message().find(c.what), std::string::npos) << c.text << " -> " << s.message();
  }
}

TEST(ObjReader, ForwardIndexBeyondAllVerticesNamesItsLine) {
  const Status s = read_error("v 0 0 0\nf 1 2 3\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_NE(s.message().find("bad.obj:5:"), std::string::npos) << s.message();
}

TEST(ObjReader, EmptyTextIsAnEmptyMesh) {
  const Mesh m = read_ok("");
  EXPECT_EQ(m.vertex_count(), 0u);
  EXPECT_EQ(m.triangle_count(), 0u);
}

TEST(ObjReader, EveryTruncatedPrefixReadsOrFailsCleanly) {
  const std::string text = std::string(kQuadVerts) + "vt 0 1\nf 1/1 2/1 3/1 4/1\n";
  for (size_t n = 0; n <= text.size(); ++n) {
    const std::string prefix = text.substr(0, n);  // own allocation: ASan sees over-reads
    StatusOr<Mesh> m = read_obj_text(prefix, "p.obj");
    if (!m.ok()) {
      EXPECT_EQ(m.status().code(), StatusCode::kBadInput) << n;
    }
  }
}

TEST(ObjReader, ReadsRealCorpusFrames) {
  const std::filesystem::path real = std::filesystem::path(MC_SHARED_DIR) / "corpus" / "real";
  const std::string tvmc = (real / "tvmc-collision" / "mesh_0000.obj").string();
  const std::string horse = (real / "horse-gallop" / "0001.obj").string();
  if (!std::filesystem::exists(tvmc) || !std::filesystem::exists(horse)) {
    GTEST_SKIP() << "corpus not found under " << real;
  }
  StatusOr<Mesh> a = read_mesh(tvmc);
  ASSERT_TRUE(a.ok()) << a.status().to_string();
  EXPECT_EQ(a->vertex_count(), 2992u);
  EXPECT_EQ(a->triangle_count(), 5976u);
  StatusOr<Mesh> b = read_mesh(horse);
  ASSERT_TRUE(b.ok()) << b.status().to_string();
  EXPECT_EQ(b->vertex_count(), 8431u);
  EXPECT_EQ(b->triangle_count(), 16843u);
  EXPECT_EQ(b->triangles[0], (Triangle{8430, 11, 12}));  // "f 8431 12 13"
}

TEST(ObjWriter, RoundTripsExactly) {
  test::TempDir dir;
  for (const Mesh& m : {test::square_pyramid(), test::awkward_values(), Mesh{}}) {
    const std::string path = dir.file("m.obj");
    ASSERT_TRUE(write_obj(path, m).ok());
    StatusOr<Mesh> back = read_mesh(path);
    ASSERT_TRUE(back.ok()) << back.status().to_string();
    EXPECT_TRUE(test::same_mesh(m, *back));
  }
}

TEST(ObjWriter, RejectsBadMeshesAndLeavesNoFile) {
  test::TempDir dir;
  Mesh m = test::square_pyramid();
  m.triangles.push_back({0, 1, 99});
  const std::string path = dir.file("bad.obj");
  EXPECT_EQ(write_obj(path, m).code(), StatusCode::kInvalidArgument);
  m = test::square_pyramid();
  m.positions[0][1] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(write_obj(path, m).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  EXPECT_EQ(write_obj(dir.file("no/such/dir/x.obj"), test::square_pyramid()).code(),
            StatusCode::kIoError);
}

}  // namespace
}  // namespace mc
