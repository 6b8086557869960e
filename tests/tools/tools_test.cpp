// The tools as a user runs them: exit codes (0 ok, 1 usage, 2 bad input, 3 corrupt stream),
// atomic outputs (a failed run leaves no file), the report JSON fields, --frames ranges, glTF
// keyframes that carry the stream's Draco payload unchanged, and the encoder's stage switches.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "codec/keyframe_codec.h"
#include "codec/mesh_io.h"
#include "codec/predicted_frame.h"
#include "format/container.h"
#include "format/file_io.h"

namespace mc {
namespace {

namespace fs = std::filesystem;

const fs::path kTvmc = fs::path(MC_SHARED_DIR) / "corpus" / "real" / "tvmc-collision";

int run(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

class ToolsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kTvmc)) GTEST_SKIP() << kTvmc << " is not there";
    dir_ = fs::temp_directory_path() /
           ("mc_tools_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    frames_ = (kTvmc / "mesh_000%d.obj").string();  // printf pattern: frames 0..9
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // Encodes the ten frames to a.mcs with a report, and reads the report.
  void encode_with_report(nlohmann::json* report) const {
    ASSERT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs") + " --report " +
                  path("r.json")),
              0);
    std::ifstream in(path("r.json"));
    *report = nlohmann::json::parse(in);
  }

  fs::path dir_;
  std::string frames_;
};

TEST_F(ToolsTest, EncodeReportInfoDecode) {
  nlohmann::json report;
  ASSERT_NO_FATAL_FAILURE(encode_with_report(&report));
  ASSERT_EQ(report["frames"].size(), 10u);
  for (const char* field : {"index", "type", "vertices", "triangles", "bytes", "draco_bytes"})
    EXPECT_TRUE(report["frames"][0].contains(field)) << field;
  EXPECT_EQ(report["frames"][0]["vertices"], 2992);
  EXPECT_EQ(report["totals"]["bytes"].get<uint64_t>(), fs::file_size(path("a.mcs")));
  EXPECT_GT(report["totals"]["draco_bytes"].get<uint64_t>(), 0u);

  EXPECT_EQ(run(std::string(MCINFO) + " " + path("a.mcs") + " --check --json"), 0);
  ASSERT_EQ(run(std::string(MCDEC) + " " + path("a.mcs") + " -o " + path("out") +
                " --frames 3:5 --format ply"),
            0);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(path("out")))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame_0003.ply", "frame_0004.ply",
                                             "frame_0005.ply"}));
  auto mesh = read_mesh(path("out/frame_0004.ply"));
  ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
  EXPECT_EQ(mesh->vertex_count(), report["frames"][4]["decoded_vertices"].get<size_t>());
}

TEST_F(ToolsTest, DracoGlbCarriesTheKeyframePayload) {
  // Keyframes: the stream's Draco payload is carried unchanged.
  ASSERT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs") + " --intra"), 0);
  ASSERT_EQ(run(std::string(MCDEC) + " " + path("a.mcs") + " -o " + path("glb") +
                " --format glb --draco --frames 2"),
            0);
  auto glb = read_mesh(path("glb/frame_0002.glb"));
  ASSERT_TRUE(glb.ok()) << glb.status().to_string();
  ASSERT_EQ(run(std::string(MCDEC) + " " + path("a.mcs") + " -o " + path("obj") +
                " --frames 2"),
            0);
  auto obj = read_mesh(path("obj/frame_0002.obj"));
  ASSERT_TRUE(obj.ok());
  EXPECT_EQ(glb->vertex_count(), obj->vertex_count());
  EXPECT_EQ(glb->triangle_count(), obj->triangle_count());
  // The GLB is little more than the Draco payload: no re-encoded, uncompressed copy.
  auto info = fmt::read_file(path("a.mcs"));
  ASSERT_TRUE(info.ok());
  EXPECT_LT(fs::file_size(path("glb/frame_0002.glb")), 2 * info->size() / 10);
}

TEST_F(ToolsTest, DracoGlbCodesPredictedFramesAtTheStreamsQp) {
  nlohmann::json report;
  ASSERT_NO_FATAL_FAILURE(encode_with_report(&report));
  ASSERT_EQ(report["frames"][3]["type"], "predicted");
  ASSERT_EQ(run(std::string(MCDEC) + " " + path("a.mcs") + " -o " + path("glb") +
                " --format glb --draco --frames 3"),
            0);
  ASSERT_EQ(run(std::string(MCDEC) + " " + path("a.mcs") + " -o " + path("ply") +
                " --format ply --frames 3"),
            0);
  auto bytes = fmt::read_file(path("glb/frame_0003.glb"));
  ASSERT_TRUE(bytes.ok());
  EXPECT_NE(std::string(bytes->begin(), bytes->end()).find("KHR_draco_mesh_compression"),
            std::string::npos);
  auto glb = read_mesh(path("glb/frame_0003.glb"));
  auto ply = read_mesh(path("ply/frame_0003.ply"));
  ASSERT_TRUE(glb.ok()) << glb.status().to_string();
  ASSERT_TRUE(ply.ok());
  EXPECT_EQ(glb->vertex_count(), ply->vertex_count());
  EXPECT_EQ(glb->triangle_count(), ply->triangle_count());
  // One more rounding at qp 11 over the frame's box: corners move by at most half a step.
  const Box3f a = bounding_box(*glb), b = bounding_box(*ply);
  float longest = 0;
  for (int c = 0; c < 3; ++c) longest = std::max(longest, b.max[c] - b.min[c]);
  const float step = longest / float((1 << 11) - 1);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LE(std::abs(a.min[c] - b.min[c]), step) << c;
    EXPECT_LE(std::abs(a.max[c] - b.max[c]), step) << c;
  }
  EXPECT_LT(bytes->size(), fs::file_size(path("ply/frame_0003.ply")) / 3);
}

// The encoder's switches that trade size for time or for a simpler stream: --no-deformed
// plans a deforming component with its rigid images only (--deformed, the default, also from
// its non-rigid fit), --no-strip keeps the seam strip in the Draco remainder. tvmc-collision
// frame 44 from a keyframe of frame 43 is one that the non-rigid fit plans smaller, with a
// strip.
TEST_F(ToolsTest, DeformedAndNoStripSwitchTheirStages) {
  std::string pair;
  for (const char* name : {"mesh_0043.obj", "mesh_0044.obj"})
    pair.append(" ").append((kTvmc / name).string());
  auto encode = [&](const std::string& name, const std::string& flags, nlohmann::json* report) {
    ASSERT_EQ(run(std::string(MCENC) + pair + " -o " + path(name + ".mcs") + " --report " +
                  path(name + ".json") + flags),
              0);
    std::ifstream in(path(name + ".json"));
    *report = nlohmann::json::parse(in);
    ASSERT_EQ((*report)["frames"][1]["type"], "predicted") << flags;
  };
  nlohmann::json full, plain, rigid, no_strip;
  ASSERT_NO_FATAL_FAILURE(encode("full", " --deformed", &full));
  ASSERT_NO_FATAL_FAILURE(encode("plain", "", &plain));
  ASSERT_NO_FATAL_FAILURE(encode("rigid", " --no-deformed", &rigid));
  ASSERT_NO_FATAL_FAILURE(encode("no_strip", " --no-strip", &no_strip));
  EXPECT_EQ(full["frames"][1]["predictor"]["source"], "deformed components");
  EXPECT_NE(rigid["frames"][1]["predictor"]["source"], "deformed components");
  EXPECT_EQ(plain["frames"][1]["bytes"], full["frames"][1]["bytes"]);
  EXPECT_LT(full["frames"][1]["bytes"].get<uint64_t>(),
            rigid["frames"][1]["bytes"].get<uint64_t>());
  EXPECT_GT(plain["frames"][1]["strip_bytes"].get<uint64_t>(), 0u);
  EXPECT_EQ(no_strip["frames"][1]["strip_bytes"].get<uint64_t>(), 0u);
  // Either way within the bound.
  for (const nlohmann::json* r : {&full, &plain, &rigid, &no_strip})
    EXPECT_LE((*r)["frames"][1]["error"]["hausdorff_rel"].get<double>(), 1e-3);
}

// Reuse splits (format 1.8): mcenc splits by default and not with --no-splits (the stream then
// stays format 1.7), and mcdec --velocities gives a split vertex the mean velocity of the
// corners it lies between, so it moves with the reused surface around it.
TEST_F(ToolsTest, SplitsUnlessTurnedOffAndSplitVerticesMoveWithTheirSurface) {
  std::string pair;
  for (const char* name : {"mesh_0042.obj", "mesh_0043.obj"})
    pair.append(" ").append((kTvmc / name).string());
  nlohmann::json with, without;
  for (auto [name, flags, report] :
       {std::tuple{"with", "", &with}, std::tuple{"without", " --no-splits", &without}}) {
    ASSERT_EQ(run(std::string(MCENC) + pair + " -o " + path(std::string(name) + ".mcs") +
                  " --report " + path(std::string(name) + ".json") + flags),
              0);
    std::ifstream in(path(std::string(name) + ".json"));
    *report = nlohmann::json::parse(in);
    ASSERT_EQ((*report)["frames"][1]["type"], "predicted") << flags;
    EXPECT_LE((*report)["frames"][1]["error"]["hausdorff_rel"].get<double>(), 1e-3);
  }
  EXPECT_GT(with["frames"][1]["predictor"]["reuse_splits"].get<uint32_t>(), 0u);
  EXPECT_EQ(without["frames"][1]["predictor"]["reuse_splits"].get<uint32_t>(), 0u);
  auto minor = [&](const std::string& name) {
    auto c = fmt::ContainerReader::open_file(path(name + ".mcs"));
    EXPECT_TRUE(c.ok());
    return c.ok() ? c->format_minor() : uint16_t(0);
  };
  EXPECT_EQ(minor("with"), 8);
  EXPECT_LE(minor("without"), 7);

  // The frame as the library decodes it: which vertices split, between which corners.
  auto container = fmt::ContainerReader::open_file(path("with.mcs"));
  ASSERT_TRUE(container.ok());
  auto key = container->read_frame(0);
  auto predicted = container->read_frame(1);
  ASSERT_TRUE(key.ok() && predicted.ok());
  auto key_mesh = decode_keyframe(*key);
  ASSERT_TRUE(key_mesh.ok());
  const DecodedFrame reference = keyframe_state(std::move(*key_mesh));
  auto frame = decode_predicted_frame(*predicted, reference, container->header().quantization_bits,
                                      uint64_t(1) << 28);
  ASSERT_TRUE(frame.ok()) << frame.status().to_string();
  ASSERT_GT(frame->split_corners.size(), 0u);

  ASSERT_EQ(run(std::string(MCDEC) + " " + path("with.mcs") + " -o " + path("ply") +
                " --format ply --velocities"),
            0);
  auto bytes = fmt::read_file(path("ply/frame_0001.ply"));
  ASSERT_TRUE(bytes.ok());
  VertexExtras extras;
  auto mesh = read_ply_bytes(*bytes, "frame_0001.ply", nullptr, &extras);
  ASSERT_TRUE(mesh.ok()) << mesh.status().to_string();
  ASSERT_EQ(extras.velocities.size(), frame->mesh.vertex_count());
  size_t moving = 0;
  for (size_t k = 0; k < frame->split_corners.size(); ++k) {
    const size_t v = frame->first_split + k;
    std::array<double, 3> mean{};
    int n = 0;
    for (uint32_t c : frame->split_corners[k]) {
      if (c == DecodedFrame::kNoSource) continue;
      for (size_t a = 0; a < 3; ++a) mean[a] += extras.velocities[c][a];
      ++n;
    }
    ASSERT_GE(n, 2);
    double speed = 0;
    for (size_t a = 0; a < 3; ++a) {
      EXPECT_NEAR(extras.velocities[v][a], mean[a] / n, 1e-5) << v;
      speed += double(extras.velocities[v][a]) * extras.velocities[v][a];
    }
    moving += speed > 0;
  }
  EXPECT_GT(moving, 0u);  // (a split on the resting slab does not move)
}

TEST_F(ToolsTest, UsageErrorsExitOne) {
  EXPECT_EQ(run(std::string(MCENC)), 1);
  EXPECT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs") + " --qp 40"), 1);
  EXPECT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs") + " --bogus"), 1);
  for (const char* bad : {" --patches nope", " --seeding nope", " --max-error 0",
                          " --residual-slack 0.2", " --residual-slack 9"})
    EXPECT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs") + bad), 1) << bad;
  EXPECT_EQ(run(std::string(MCDEC) + " x.mcs"), 1);
  EXPECT_FALSE(fs::exists(path("a.mcs")));
}

TEST_F(ToolsTest, BadInputExitsTwoAndLeavesNoOutput) {
  {
    std::ofstream bad(path("bad.obj"));
    bad << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n";
  }
  EXPECT_EQ(run(std::string(MCENC) + " " + (kTvmc / "mesh_0000.obj").string() + " " +
                path("bad.obj") + " -o " + path("a.mcs")),
            2);
  EXPECT_EQ(run(std::string(MCENC) + " " + path("missing_*.obj") + " -o " + path("a.mcs")), 2);
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename(), "bad.obj") << "left behind: " << e.path();
}

TEST_F(ToolsTest, CorruptStreamExitsThreeAndLeavesNoOutput) {
  ASSERT_EQ(run(std::string(MCENC) + " '" + frames_ + "' -o " + path("a.mcs")), 0);
  auto bytes = fmt::read_file(path("a.mcs"));
  ASSERT_TRUE(bytes.ok());
  std::vector<uint8_t> damaged = *bytes;
  damaged[damaged.size() / 2] ^= 0xFF;  // inside a frame payload
  ASSERT_TRUE(fmt::write_file_atomic(path("damaged.mcs"), damaged).ok());
  EXPECT_EQ(run(std::string(MCDEC) + " " + path("damaged.mcs") + " -o " + path("out")), 3);
  EXPECT_TRUE(!fs::exists(path("out")) || fs::is_empty(path("out")));
  EXPECT_EQ(run(std::string(MCINFO) + " " + path("damaged.mcs") + " --check"), 3);
  std::vector<uint8_t> truncated(bytes->begin(), bytes->begin() + long(bytes->size() / 3));
  ASSERT_TRUE(fmt::write_file_atomic(path("truncated.mcs"), truncated).ok());
  EXPECT_EQ(run(std::string(MCINFO) + " " + path("truncated.mcs")), 3);
}

}  // namespace
}  // namespace mc
