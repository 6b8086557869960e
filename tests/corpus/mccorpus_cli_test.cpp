// Tests of tools/mccorpus: the command line a user types, its files and its exit codes
// (1 usage, 0 success; see base/status.h).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace {

int run_mccorpus(const std::string& args) {
  const std::string cmd = std::string(MCCORPUS_PATH) + " " + args + " >/dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/mccorpus_cli_" + name;
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(MccorpusCli, WritesFramesAndTransforms) {
  const std::string dir = fresh_dir("cube");
  ASSERT_EQ(run_mccorpus("cube -o " + dir + " --frames 2 --resolution 16 --seed 4"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0000.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0001.obj"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/frame_0002.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/transforms.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/sequence.json"));
}

TEST(MccorpusCli, PlyAndNoTransformsForNonRigidKinds) {
  const std::string dir = fresh_dir("splash");
  ASSERT_EQ(run_mccorpus("splash -o " + dir + " --frames 1 --resolution 16 --format ply"), 0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0000.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/transforms.json"));
}

TEST(MccorpusCli, UsageErrorsExitWithOne) {
  const std::string dir = fresh_dir("bad");
  EXPECT_EQ(run_mccorpus("jelly -o " + dir), 1);
  EXPECT_EQ(run_mccorpus("blobs"), 1);  // no -o
  EXPECT_EQ(run_mccorpus("blobs -o " + dir + " --resolution 4"), 1);
  EXPECT_EQ(run_mccorpus("blobs -o " + dir + " --frames 0"), 1);
  EXPECT_EQ(run_mccorpus("blobs -o " + dir + " --format stl"), 1);
  EXPECT_FALSE(std::filesystem::exists(dir + "/frame_0000.obj"));
}

}  // namespace
