// Tests of read_mesh (codec/mesh_io.cpp): format by extension in any case, by magic bytes for
// unknown extensions, errors for missing and unknown files, and every writer's output read
// back identically whatever its file name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "codec/mesh_io.h"
#include "format/file_io.h"
#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

TEST(ReadMesh, DetectsFormatByMagicWhenTheExtensionIsUnknown) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  ASSERT_TRUE(write_ply(dir.file("a.ply"), m).ok());
  ASSERT_TRUE(write_glb(dir.file("a.glb"), m).ok());
  ASSERT_TRUE(write_obj(dir.file("a.obj"), m).ok());
  for (const char* name : {"a.ply", "a.glb", "a.obj"}) {
    const std::string renamed = dir.file(std::string(name) + ".frame");
    std::filesystem::copy_file(dir.file(name), renamed);
    StatusOr<Mesh> back = read_mesh(renamed);
    ASSERT_TRUE(back.ok()) << name << ": " << back.status().to_string();
    EXPECT_TRUE(test::same_mesh(m, *back)) << name;
  }
}

TEST(ReadMesh, ExtensionsAreCaseInsensitive) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  ASSERT_TRUE(write_ply(dir.file("A.PLY"), m).ok());
  StatusOr<Mesh> back = read_mesh(dir.file("A.PLY"));
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_TRUE(test::same_mesh(m, *back));
}

TEST(ReadMesh, ReadsAsciiStlByExtensionAndReportsDroppedNormals) {
  test::TempDir dir;
  std::ofstream(dir.file("t.stl")) << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                                      "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
  ReadReport report;
  StatusOr<Mesh> m = read_mesh(dir.file("t.stl"), &report);
  ASSERT_TRUE(m.ok()) << m.status().to_string();
  EXPECT_EQ(m->triangle_count(), 1u);
  EXPECT_EQ(report.dropped_normals, 1u);
}

TEST(ReadMesh, MissingAndUnknownFilesAreErrors) {
  test::TempDir dir;
  EXPECT_EQ(read_mesh(dir.file("none.obj")).status().code(), StatusCode::kIoError);
  const std::vector<uint8_t> junk = {0x00, 0x01, 0x02, 0xFF, 0x00};
  ASSERT_TRUE(fmt::write_file_atomic(dir.file("x.bin"), junk).ok());
  const Status s = read_mesh(dir.file("x.bin")).status();
  EXPECT_EQ(s.code(), StatusCode::kBadInput);
  EXPECT_NE(s.message().find("x.bin"), std::string::npos);
  ASSERT_TRUE(fmt::write_file_atomic(dir.file("bad.glb"), junk).ok());
  EXPECT_EQ(read_mesh(dir.file("bad.glb")).status().code(), StatusCode::kBadInput);
}

TEST(ReadMesh, EveryWriterReadsBackIdentically) {
  test::TempDir dir;
  for (const Mesh& m : {test::square_pyramid(), test::awkward_values()}) {
    ASSERT_TRUE(write_obj(dir.file("m.obj"), m).ok());
    ASSERT_TRUE(write_ply(dir.file("m.ply"), m).ok());
    ASSERT_TRUE(write_glb(dir.file("m.glb"), m).ok());
    for (const char* name : {"m.obj", "m.ply", "m.glb"}) {
      StatusOr<Mesh> back = read_mesh(dir.file(name));
      ASSERT_TRUE(back.ok()) << name << ": " << back.status().to_string();
      EXPECT_TRUE(test::same_mesh(m, *back)) << name;
    }
  }
}

// Reads `bytes` with the reader for `ext`; only ok, kBadInput or kLimitExceeded may come out.
void expect_clean_result(const std::vector<uint8_t>& bytes, const std::string& ext) {
  StatusOr<Mesh> m = bad_input("unset");
  if (ext == ".obj") {
    m = read_obj_text(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                      "m.obj");
  } else if (ext == ".ply") {
    m = read_ply_bytes(bytes, "m.ply");
  } else if (ext == ".stl") {
    m = read_stl_bytes(bytes, "m.stl");
  } else {
    m = read_gltf_bytes(bytes, "m.glb", true);
  }
  if (!m.ok()) {
    EXPECT_TRUE(m.status().code() == StatusCode::kBadInput ||
                m.status().code() == StatusCode::kLimitExceeded)
        << ext << ": " << m.status().to_string();
  } else {
    for (const Triangle& t : m->triangles) {
      for (uint32_t i : t) ASSERT_LT(i, m->vertex_count()) << ext;
    }
  }
}

TEST(ReadMesh, MutatedInputsFailCleanlyOrReadValidMeshes) {
  test::TempDir dir;
  const Mesh m = test::square_pyramid();
  ASSERT_TRUE(write_obj(dir.file("m.obj"), m).ok());
  ASSERT_TRUE(write_ply(dir.file("m.ply"), m).ok());
  ASSERT_TRUE(write_glb(dir.file("m.glb"), m).ok());
  std::mt19937 rng(12345);
  for (const std::string ext : {".obj", ".ply", ".glb"}) {
    StatusOr<std::vector<uint8_t>> good = fmt::read_file(dir.file("m" + ext));
    ASSERT_TRUE(good.ok());
    for (int round = 0; round < 300; ++round) {
      std::vector<uint8_t> bytes = *good;
      const int flips = 1 + int(rng() % 4);
      for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] = uint8_t(rng());
      if (rng() % 4 == 0) bytes.resize(rng() % bytes.size());
      expect_clean_result(bytes, ext);
      expect_clean_result(bytes, ".stl");
    }
  }
}

}  // namespace
}  // namespace mc
