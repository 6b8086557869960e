// Tests of the STL reader (codec/stl_io.cpp): binary and ascii, welding of identical corners,
// a binary file whose header starts with "solid", triangle counts checked against the size.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "codec/mesh_io.h"
#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

void put_f32(std::vector<uint8_t>& out, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(out, bits);
}

// Binary STL of `mesh`'s triangles, three corners each, with an 80-byte `header`.
std::vector<uint8_t> binary_stl(const Mesh& mesh, const std::string& header) {
  std::vector<uint8_t> out(80, 0);
  std::memcpy(out.data(), header.data(), std::min<size_t>(80, header.size()));
  put_u32(out, uint32_t(mesh.triangles.size()));
  for (const Triangle& t : mesh.triangles) {
    for (int i = 0; i < 3; ++i) put_f32(out, 0.0f);  // normal
    for (uint32_t v : t) {
      for (float x : mesh.positions[v]) put_f32(out, x);
    }
    out.push_back(0);
    out.push_back(0);
  }
  return out;
}

TEST(StlReader, WeldsBinaryCornersIntoSharedVertices) {
  const Mesh pyramid = test::square_pyramid();
  StatusOr<Mesh> m = read_stl_bytes(binary_stl(pyramid, "binary"), "t.stl");
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  // Corners are numbered in order of first appearance: 0 1 4 2 3 of the source.
  const std::vector<Vec3f> p = pyramid.positions;
  EXPECT_EQ(m->positions, (std::vector<Vec3f>{p[0], p[1], p[4], p[2], p[3]}));
  EXPECT_EQ(m->triangles, (std::vector<Triangle>{{0, 1, 2}, {1, 3, 2}, {3, 4, 2}, {4, 0, 2}}));
}

TEST(StlReader, BinaryFileWhoseHeaderSaysSolidIsStillBinary) {
  const Mesh pyramid = test::square_pyramid();
  StatusOr<Mesh> m = read_stl_bytes(binary_stl(pyramid, "solid pretending"), "t.stl");
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->triangle_count(), 4u);
  EXPECT_EQ(m->vertex_count(), 5u);
}

TEST(StlReader, WeldsNegativeZeroWithZero) {
  Mesh two;
  two.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.0f, 0, 0}, {0, 0, 1}};
  two.triangles = {{0, 1, 2}, {3, 2, 4}};
  StatusOr<Mesh> m = read_stl_bytes(binary_stl(two, ""), "t.stl");
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->vertex_count(), 4u);
  EXPECT_EQ(m->triangles[1], (Triangle{0, 2, 3}));
}

TEST(StlReader, RejectsCountThatDisagreesWithSize) {
  std::vector<uint8_t> bytes = binary_stl(test::square_pyramid(), "");
  bytes[80] = 200;  // claims 200 triangles
  StatusOr<Mesh> m = read_stl_bytes(bytes, "t.stl");
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kBadInput);
  EXPECT_NE(m.status().message().find("t.stl"), std::string::npos);
  bytes.resize(40);
  EXPECT_EQ(read_stl_bytes(bytes, "t.stl").status().code(), StatusCode::kBadInput);
}

TEST(StlReader, RejectsNonFiniteBinaryCoordinates) {
  Mesh m = test::square_pyramid();
  m.positions[4][2] = std::numeric_limits<float>::infinity();
  StatusOr<Mesh> r = read_stl_bytes(binary_stl(m, ""), "t.stl");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("triangle 0"), std::string::npos) << r.status().message();
}

constexpr std::string_view kAsciiStl =
    "solid square\n"
    "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
    "      vertex 1 1 0\n    endloop\n  endfacet\n"
    "  facet normal 0 0 1\r\n    outer loop\r\n      vertex 0 0 0\r\n      vertex 1 1 0\r\n"
    "      vertex 0 1 0\r\n    endloop\r\n  endfacet\r\n"
    "endsolid square\n";

TEST(StlReader, ReadsAsciiAndWelds) {
  StatusOr<Mesh> m = read_stl_bytes(test::bytes_of(kAsciiStl), "a.stl");
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->vertex_count(), 4u);
  ASSERT_EQ(m->triangle_count(), 2u);
  EXPECT_EQ(m->triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(m->positions[3], (Vec3f{0, 1, 0}));
}

TEST(StlReader, MalformedAsciiNamesLine) {
  std::string text(kAsciiStl);
  text.replace(text.find("vertex 1 1 0"), 12, "vertex 1 q 0");
  StatusOr<Mesh> m = read_stl_bytes(test::bytes_of(text), "a.stl");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("a.stl:6:"), std::string::npos) << m.status().message();
  const std::string cut(kAsciiStl.substr(0, kAsciiStl.size() - 16));
  EXPECT_EQ(read_stl_bytes(test::bytes_of(cut), "a.stl").status().code(), StatusCode::kBadInput);
  std::string nan_text(kAsciiStl);
  nan_text.replace(nan_text.find("vertex 0 1 0"), 12, "vertex 0 nan 0");
  m = read_stl_bytes(test::bytes_of(nan_text), "a.stl");
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("non-finite"), std::string::npos);
}

TEST(StlReader, EveryTruncatedAsciiPrefixFailsCleanly) {
  // Prefixes that stop before "endsolid" is complete.
  for (size_t n = 0; n < kAsciiStl.rfind("endsolid") + 8; ++n) {
    const std::vector<uint8_t> prefix = test::bytes_of(kAsciiStl.substr(0, n));
    EXPECT_FALSE(read_stl_bytes(prefix, "a.stl").ok()) << n;
  }
}

}  // namespace
}  // namespace mc
