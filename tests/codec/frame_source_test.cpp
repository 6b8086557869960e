// Tests of the frame sources (codec/frame_source.cpp): natural order, and the expansion of
// directories, globs, printf patterns and file lists, with errors naming the input.
#include "codec/frame_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "tests/codec/mesh_io_test_util.h"

namespace mc {
namespace {

TEST(NaturalLess, OrdersDigitRunsByValue) {
  EXPECT_TRUE(natural_less("frame_2", "frame_10"));
  EXPECT_FALSE(natural_less("frame_10", "frame_2"));
  EXPECT_TRUE(natural_less("a9b", "a10a"));
  EXPECT_TRUE(natural_less("x1y2", "x1y10"));
  EXPECT_TRUE(natural_less("frame", "frame_1"));
  EXPECT_TRUE(natural_less("f_007.obj", "f_08.obj"));
  EXPECT_TRUE(natural_less("99999999999999999999", "100000000000000000000"));
  // Equal values with different zero padding: still a strict, total order.
  EXPECT_NE(natural_less("f01", "f1"), natural_less("f1", "f01"));
  EXPECT_FALSE(natural_less("same", "same"));
  std::vector<std::string> v = {"m10.obj", "m2.obj", "m1.obj", "m01.obj", "m100.obj", "m9.obj"};
  std::sort(v.begin(), v.end(), natural_less);
  EXPECT_EQ(v, (std::vector<std::string>{"m01.obj", "m1.obj", "m2.obj", "m9.obj", "m10.obj",
                                         "m100.obj"}));
}

TEST(HasMeshExtension, IsCaseInsensitive) {
  EXPECT_TRUE(has_mesh_extension("a/b.OBJ"));
  EXPECT_TRUE(has_mesh_extension("x.Glb"));
  EXPECT_TRUE(has_mesh_extension("x.gltf"));
  EXPECT_FALSE(has_mesh_extension("x.mtl"));
  EXPECT_FALSE(has_mesh_extension("dir.obj/readme"));
  EXPECT_FALSE(has_mesh_extension("noext"));
}

class FrameInputs : public ::testing::Test {
 protected:
  void touch(const std::string& name) { std::ofstream(dir_.file(name)) << "v 0 0 0\n"; }
  std::string f(const std::string& name) const { return dir_.file(name); }
  test::TempDir dir_;
};

TEST_F(FrameInputs, DirectoryListsMeshFilesInNaturalOrder) {
  for (const char* n : {"frame_10.obj", "frame_2.OBJ", "frame_1.ply", "notes.txt", "a.mtl"}) {
    touch(n);
  }
  std::filesystem::create_directory(f("sub.obj"));  // a directory, not a frame
  StatusOr<std::vector<std::string>> r = expand_frame_inputs({dir_.path().string()});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, (std::vector<std::string>{f("frame_1.ply"), f("frame_2.OBJ"), f("frame_10.obj")}));
}

TEST_F(FrameInputs, GlobMatchesInNaturalOrder) {
  for (const char* n : {"m_10.obj", "m_9.obj", "m_1.obj", "m_1.ply"}) touch(n);
  StatusOr<std::vector<std::string>> r = expand_frame_inputs({f("m_*.obj")});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, (std::vector<std::string>{f("m_1.obj"), f("m_9.obj"), f("m_10.obj")}));
}

TEST_F(FrameInputs, PrintfPatternCountsFromZeroOrOneUntilTheFirstGap) {
  for (const char* n : {"frame_0001.obj", "frame_0002.obj", "frame_0003.obj", "frame_0005.obj"}) {
    touch(n);
  }
  StatusOr<std::vector<std::string>> r = expand_frame_inputs({f("frame_%04d.obj")});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, (std::vector<std::string>{f("frame_0001.obj"), f("frame_0002.obj"),
                                         f("frame_0003.obj")}));
  for (const char* n : {"s0.ply", "s1.ply", "s2.ply"}) touch(n);
  r = expand_frame_inputs({f("s%d.ply")});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, (std::vector<std::string>{f("s0.ply"), f("s1.ply"), f("s2.ply")}));
}

TEST_F(FrameInputs, SeveralFilesKeepTheGivenOrder) {
  for (const char* n : {"b.obj", "a.obj", "c.stl"}) touch(n);
  StatusOr<std::vector<std::string>> r =
      expand_frame_inputs({f("c.stl"), f("a.obj"), f("b.obj")});
  ASSERT_TRUE(r.ok()) << r.status().to_string();
  EXPECT_EQ(*r, (std::vector<std::string>{f("c.stl"), f("a.obj"), f("b.obj")}));
}

TEST_F(FrameInputs, InputsThatMatchNothingAreErrorsNamingThem) {
  touch("only.txt");
  const Status missing = expand_frame_inputs({f("none.obj")}).status();
  EXPECT_EQ(missing.code(), StatusCode::kIoError);
  EXPECT_NE(missing.message().find(f("none.obj")), std::string::npos);
  const Status empty_dir = expand_frame_inputs({dir_.path().string()}).status();
  EXPECT_EQ(empty_dir.code(), StatusCode::kIoError);
  EXPECT_NE(empty_dir.message().find(dir_.path().string()), std::string::npos);
  const Status glob = expand_frame_inputs({f("*.obj")}).status();
  EXPECT_EQ(glob.code(), StatusCode::kIoError);
  EXPECT_NE(glob.message().find(f("*.obj")), std::string::npos);
  const Status pattern = expand_frame_inputs({f("x_%03d.obj")}).status();
  EXPECT_EQ(pattern.code(), StatusCode::kIoError);
  EXPECT_NE(pattern.message().find(f("x_%03d.obj")), std::string::npos);
  EXPECT_EQ(expand_frame_inputs({f("x_%s.obj")}).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(expand_frame_inputs({f("x_%d_%d.obj")}).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(expand_frame_inputs({}).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace mc
