// Tests of `mcmatch SRC TGT` and `mcmatch --sequence` (tools/mcmatch_match, mcmatch_sequence),
// run as a user runs them, on the committed blobs sequence.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const fs::path kBlobs = fs::path(MC_SOURCE_DIR) / "corpus" / "sequences" / "blobs";

int run(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in, nullptr, false);
}

class McmatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mc_mcmatch_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string frame(int i) {
    return (kBlobs / ("frame_000" + std::to_string(i) + ".obj")).string();
  }
  fs::path dir_;
};

TEST_F(McmatchTest, TwoMeshesGiveTheIssuesJsonAndAGlb) {
  ASSERT_EQ(run(std::string(MCMATCH) + " " + frame(0) + " " + frame(1) + " --threads 2 --json " +
                path("m.json") + " --out " + path("m.glb")),
            0);
  const nlohmann::json j = read_json(path("m.json"));
  ASSERT_FALSE(j.is_discarded());
  for (const char* key : {"source_area_fraction", "target_area_fraction", "error_per_area",
                          "error_per_area_rel", "patches"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["target_area_fraction"].get<double>(), 0.5);
  ASSERT_GT(j["patches"].size(), 1u);
  double area = 0;
  for (const auto& p : j["patches"]) {
    ASSERT_EQ(p["rotation"].size(), 9u);
    ASSERT_EQ(p["translation"].size(), 3u);
    EXPECT_GE(p["error"].get<double>(), 0.0);
    area += p["target_area"].get<double>();
  }
  EXPECT_NEAR(area / j["target_area"].get<double>(), j["target_area_fraction"].get<double>(), 1e-9);
  EXPECT_GT(fs::file_size(path("m.glb")), 1000u);
}

TEST_F(McmatchTest, SequenceGivesTableJsonAndPlot) {
  ASSERT_EQ(run(std::string(MCMATCH) + " --sequence " + frame(0) + " " + frame(1) + " " + frame(2) +
                " --report " + path("t.md") + " --json " + path("t.json") + " --plot " + path("t.svg")),
            0);
  const nlohmann::json j = read_json(path("t.json"));
  ASSERT_FALSE(j.is_discarded());
  ASSERT_EQ(j["pairs"].size(), 2u);
  EXPECT_GT(j["mean_target_area_fraction"].get<double>(), 0.5);
  const int persistence = j["persistence"]["from_first"].get<int>();
  EXPECT_GE(persistence, 1);
  EXPECT_LE(persistence, 2);
  std::ifstream md(path("t.md"));
  const std::string table((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(table.find("Mean |"), std::string::npos);
  EXPECT_NE(table.find("Patch persistence"), std::string::npos);
  std::ifstream svg(path("t.svg"));
  const std::string plot((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_EQ(plot.rfind("<svg", 0), 0u);
  EXPECT_NE(plot.find("<polyline"), std::string::npos);
}

TEST_F(McmatchTest, BadInputAndUsage) {
  EXPECT_EQ(run(std::string(MCMATCH) + " " + path("missing.obj") + " " + frame(1)), 2);
  EXPECT_EQ(run(std::string(MCMATCH) + " " + frame(0)), 1);
  EXPECT_EQ(run(std::string(MCMATCH) + " " + frame(0) + " " + frame(1) + " --seeding nope"), 1);
  EXPECT_EQ(run(std::string(MCMATCH) + " --sequence " + frame(0)), 1);
}

}  // namespace
