// Tests of the PLY reader and writer (codec/ply_io.cpp): ascii and both binary byte orders,
// any numeric vertex type, list types, skipped elements and properties, header counts that
// exceed the data, malformed input, and write -> read round trips with vertex extras.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

StatusOr<Mesh> read(const std::vector<uint8_t>& bytes, ReadReport* report = nullptr) {
  return read_ply_bytes(bytes, "t.ply", report);
}

// Appends `v` in the chosen byte order.
template <typename T>
void put(std::vector<uint8_t>& out, T v, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) {
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  }
  out.insert(out.end(), b, b + sizeof(T));
}

// A binary PLY with double x, short y, uchar z, an unused float, a skipped "material"
// element before the faces, and a face list of ushort count / uint indices with one quad.
std::vector<uint8_t> binary_ply(bool big_endian) {
  const std::string header = std::string("ply\nformat ") +
                             (big_endian ? "binary_big_endian" : "binary_little_endian") +
                             " 1.0\ncomment test\nelement vertex 4\nproperty double x\n"
                             "property short y\nproperty uchar z\nproperty float confidence\n"
                             "element material 2\nproperty list uchar float weights\n"
                             "property int kind\n"
                             "element face 2\nproperty uchar flags\n"
                             "property list ushort uint vertex_index\nend_header\n";
  std::vector<uint8_t> out = test::bytes_of(header);
  const double xs[4] = {0.5, 1.25, -2.0, 3.0};
  for (int v = 0; v < 4; ++v) {
    put<double>(out, xs[v], big_endian);
    put<int16_t>(out, int16_t(-v), big_endian);
    put<uint8_t>(out, uint8_t(200 + v), big_endian);
    put<float>(out, 0.9f, big_endian);
  }
  for (int m = 0; m < 2; ++m) {
    put<uint8_t>(out, 2, big_endian);
    put<float>(out, 1.0f, big_endian);
    put<float>(out, 2.0f, big_endian);
    put<int32_t>(out, m, big_endian);
  }
  put<uint8_t>(out, 7, big_endian);
  put<uint16_t>(out, 3, big_endian);
  for (uint32_t i : {0u, 1u, 2u}) put<uint32_t>(out, i, big_endian);
  put<uint8_t>(out, 7, big_endian);
  put<uint16_t>(out, 4, big_endian);
  for (uint32_t i : {0u, 1u, 2u, 3u}) put<uint32_t>(out, i, big_endian);
  return out;
}

void expect_binary_mesh(const Mesh& m) {
  ASSERT_EQ(m.vertex_count(), 4u);
  EXPECT_EQ(m.positions[1], (Vec3f{1.25f, -1.0f, 201.0f}));
  EXPECT_EQ(m.positions[2], (Vec3f{-2.0f, -2.0f, 202.0f}));
  ASSERT_EQ(m.triangle_count(), 3u);
  EXPECT_EQ(m.triangles[0], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (Triangle{0, 1, 2}));
  EXPECT_EQ(m.triangles[2], (Triangle{0, 2, 3}));
}

TEST(PlyReader, ReadsBinaryLittleEndian) {
  ReadReport report;
  StatusOr<Mesh> m = read(binary_ply(false), &report);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  expect_binary_mesh(*m);
  EXPECT_EQ(report.polygons_triangulated, 1u);
}

TEST(PlyReader, ReadsBinaryBigEndian) {
  StatusOr<Mesh> m = read(binary_ply(true));
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  expect_binary_mesh(*m);
}

TEST(PlyReader, ReadsAsciiWithCrlfAndSkipsExtras) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nelement vertex 4\r\n"
      "property float x\r\nproperty float y\r\nproperty float z\r\nproperty float nx\r\n"
      "element face 1\r\nproperty list uchar int vertex_indices\r\n"
      "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
      "0 0 0 1\r\n1 0 0 1\r\n1 1 0 1\r\n0 1 0.5 1\r\n4 0 1 2 3\r\n0 1\r\n";
  ReadReport report;
  StatusOr<Mesh> m = read(test::bytes_of(text), &report);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  ASSERT_EQ(m->vertex_count(), 4u);
  EXPECT_EQ(m->positions[3], (Vec3f{0, 1, 0.5f}));
  ASSERT_EQ(m->triangle_count(), 2u);
  EXPECT_EQ(m->triangles[1], (Triangle{0, 2, 3}));
  EXPECT_EQ(report.dropped_normals, 4u);
  EXPECT_EQ(report.polygons_triangulated, 1u);
}

TEST(PlyReader, AsciiUnderflowReadsAsZeroAndOverflowIsRejected) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\n"
                           "property double y\nproperty double z\nend_header\n";
  StatusOr<Mesh> m = read(test::bytes_of(head + "1e-400 -2.5E-500 +3\n"));
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->positions[0], (Vec3f{0, 0, 3}));
  m = read(test::bytes_of(head + "1e400 0 0\n"));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("non-finite"), std::string::npos);
  m = read(test::bytes_of(head + "1e300 0 0\n"));  // finite double, not a finite float
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("vertex 0"), std::string::npos);
}

TEST(PlyReader, ExtrasIdsMustBeUint32) {
  const std::string text = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                           "property float y\nproperty float z\nproperty float id\nend_header\n"
                           "0 0 0 -1\n";
  VertexExtras extras;
  EXPECT_TRUE(read_ply_bytes(test::bytes_of(text), "t.ply").ok());  // not asked for: ignored
  const Status s = read_ply_bytes(test::bytes_of(text), "t.ply", nullptr, &extras).status();
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_NE(s.message().find("id"), std::string::npos);
}

TEST(PlyReader, RejectsCountsBeyondTheData) {
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  StatusOr<Mesh> m = read(test::bytes_of(text + std::string(24, '\0')));
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.status().code(), StatusCode::kBadInput);
  EXPECT_NE(m.status().message().find("claims 4000000000"), std::string::npos);
}

TEST(PlyReader, MalformedInputIsBadInput) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                           "property float y\nproperty float z\nelement face 1\n"
                           "property list uchar int vertex_indices\nend_header\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n";
  struct Case {
    std::string text, what;
  };
  const Case cases[] = {
      {head + verts + "3 0 1 3\n", "out of range"},
      {head + verts + "3 0 1 -1\n", "negative index"},
      {head + verts + "2 0 1\n", "fewer than 3"},
      {head + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n", "vertex 1"},
      {head + "0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", "line 11"},
      {head + verts + "3 0 1\n", "truncated"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "end_header"},
      {"ply\nformat ascii 2.0\nend_header\n", "t.ply:2"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "x, y or z"},
      {"PLY\n", "not a PLY"},
  };
  for (const Case& c : cases) {
    StatusOr<Mesh> m = read(test::bytes_of(c.text));
    ASSERT_FALSE(m.ok()) << c.text;
    EXPECT_EQ(m.status().code(), StatusCode::kBadInput) << c.text;
    EXPECT_NE(m.status().message().find(c.what), std::string::npos)
        << c.text << " -> " << m.status().message();
  }
}

TEST(PlyReader, EveryTruncatedPrefixFailsCleanly) {
  const std::vector<uint8_t> full = binary_ply(false);
  for (size_t n = 0; n < full.size(); ++n) {
    const std::vector<uint8_t> prefix(full.begin(), full.begin() + long(n));
    StatusOr<Mesh> m = read(prefix);
    EXPECT_FALSE(m.ok()) << n;
  }
}

TEST(PlyWriter, RoundTripsWithExtras) {
  test::TempDir dir;
  const Mesh m = test::awkward_values();
  VertexExtras extras;
  extras.ids = {7, 0, 4000000000u};
  extras.velocities = {{1, 2, 3}, {-0.5f, 0, 1e-30f}, {0, 0, 0}};
  const std::string path = dir.file("m.ply");
  ASSERT_TRUE(write_ply(path, m, &extras).ok());
  StatusOr<Mesh> plain = read_mesh(path);
  ASSERT_TRUE(plain.ok()) << plain.status().to_string();
  EXPECT_TRUE(test::same_mesh(m, *plain));
  StatusOr<std::vector<uint8_t>> bytes = fmt::read_file(path);
  ASSERT_TRUE(bytes.ok());
  VertexExtras back;
  StatusOr<Mesh> with = read_ply_bytes(*bytes, path, nullptr, &back);
  ASSERT_TRUE(with.ok()) << with.status().to_string();
  EXPECT_EQ(back.ids, extras.ids);
  EXPECT_EQ(back.velocities, extras.velocities);
}

TEST(PlyWriter, RoundTripsWithoutExtrasAndRejectsMismatchedExtras) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  ASSERT_TRUE(write_ply(dir.file("a.ply"), m).ok());
  StatusOr<Mesh> back = read_mesh(dir.file("a.ply"));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_TRUE(test::same_mesh(m, *back));
  VertexExtras extras;
  extras.ids = {1, 2};
  EXPECT_EQ(write_ply(dir.file("b.ply"), m, &extras).code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir.file("b.ply")));
}

}  // namespace
}  // namespace mc
