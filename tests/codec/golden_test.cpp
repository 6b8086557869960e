// Golden streams: every .mcs file under corpus/golden/v1.<minor>/ must decode, forever, to
// meshes whose counts and checksums are recorded in that folder's checksums.txt
// ("<file> <frame> <vertices> <triangles> <crc32c of positions then triangles, hex>"), and its
// file header must say format 1.<minor>. v1.0 holds keyframe-only streams, v1.1 predicted
// frames with zstd residuals, v1.2 predicted frames with range-coded residuals, v1.3 predicted
// frames whose remainders are welded by position (rigid-0-3 by the weld rule's search alone,
// tvmc-collision-0-1 with weld exceptions), v1.4 predicted frames whose seam fill the decoder
// derives (tvmc-collision-fill-0-2: frame 1 with a remainder, frame 2 with the fill alone), v1.5
// predicted frames with a coded strip (tvmc-collision-strip-0-2: frame 1's 11 strip triangles
// against its remainder, frame 2 the fill alone, as in v1.4), v1.6 predicted frames whose labels
// are coded by their neighbours (tvmc-collision-labels-25-27: a keyframe and two predicted
// frames of 19 and 21 patches), v1.7 predicted frames whose labels are a flood from seeds
// (tvmc-collision-flood-25-27: the same frames, 19 and 20 patches), v1.8 predicted frames that
// split reused triangles (tvmc-collision-splits-42-44: a keyframe and two predicted frames of 19
// and 21 splits). A
// file name in two folders is the same frames in two versions (v1.2/static-0-3 is
// v1.1/static-0-3 with its predicted frames written again with range-coded residuals): both
// must decode alike.
//
// To add a golden stream: encode it with a released mcenc, put it in the folder of its format
// version, and run this test once with MC_WRITE_GOLDEN_CHECKSUMS=1 to rewrite the checksums.txt
// files; review the diff. Never rewrite the checksums of an existing file: a change there
// means old streams broke.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "codec/decoder.h"
#include "format/container.h"
#include "format/crc32c.h"

namespace mc {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenRoot = fs::path(MC_SOURCE_DIR) / "corpus" / "golden";

// Every format version that has golden streams, with its minor version.
struct GoldenVersion {
  const char* folder;
  uint16_t minor;
};
constexpr GoldenVersion kGoldenVersions[] = {{"v1.0", 0}, {"v1.1", 1}, {"v1.2", 2},
                                             {"v1.3", 3}, {"v1.4", 4}, {"v1.5", 5},
                                             {"v1.6", 6}, {"v1.7", 7}, {"v1.8", 8}};

std::string mesh_checksum(const Mesh& mesh) {
  uint32_t crc = fmt::crc32c(mesh.positions.data(), mesh.positions.size() * sizeof(Vec3f));
  crc = fmt::crc32c(mesh.triangles.data(), mesh.triangles.size() * sizeof(Triangle), crc);
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%08x", crc);
  return buffer;
}

std::vector<std::string> decode_lines(const fs::path& file) {
  std::vector<std::string> lines;
  auto decoder = Decoder::open_file(file.string());
  EXPECT_TRUE(decoder.ok()) << decoder.status().to_string();
  if (!decoder.ok()) return lines;
  for (uint32_t i = 0; i < decoder->frame_count(); ++i) {
    auto mesh = decoder->decode_frame(i);
    EXPECT_TRUE(mesh.ok()) << file << " frame " << i << ": " << mesh.status().to_string();
    if (!mesh.ok()) continue;
    std::ostringstream line;
    line << file.filename().string() << ' ' << i << ' ' << mesh->vertex_count() << ' '
         << mesh->triangle_count() << ' ' << mesh_checksum(*mesh);
    lines.push_back(line.str());
  }
  return lines;
}

std::vector<fs::path> golden_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".mcs") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void check_golden_folder(const GoldenVersion& version) {
  const fs::path dir = kGoldenRoot / version.folder;
  ASSERT_TRUE(fs::exists(dir)) << dir;
  const std::vector<fs::path> files = golden_files(dir);
  ASSERT_GE(files.size(), 1u) << "golden streams are missing in " << dir;
  std::vector<std::string> actual;
  for (const fs::path& f : files) {
    auto container = fmt::ContainerReader::open_file(f.string());
    ASSERT_TRUE(container.ok()) << container.status().to_string();
    EXPECT_EQ(container->format_minor(), version.minor) << f;
    for (std::string& line : decode_lines(f)) actual.push_back(std::move(line));
  }

  const fs::path checksums = dir / "checksums.txt";
  if (std::getenv("MC_WRITE_GOLDEN_CHECKSUMS")) {
    std::ofstream out(checksums);
    for (const std::string& line : actual) out << line << '\n';
    GTEST_SKIP() << "rewrote " << checksums;
  }
  std::ifstream in(checksums);
  ASSERT_TRUE(in) << checksums;
  std::vector<std::string> expected;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) expected.push_back(line);
  EXPECT_EQ(actual, expected) << dir;
}

TEST(Golden, EveryGoldenStreamDecodesToItsRecordedChecksums) {
  for (const GoldenVersion& v : kGoldenVersions) {
    SCOPED_TRACE(v.folder);
    check_golden_folder(v);
  }
}

TEST(Golden, TheSameFramesDecodeAlikeInEveryVersion) {
  std::map<std::string, std::vector<std::string>> seen;  // file name -> lines without the name
  size_t pairs = 0;
  for (const GoldenVersion& v : kGoldenVersions) {
    for (const fs::path& f : golden_files(kGoldenRoot / v.folder)) {
      std::vector<std::string> lines = decode_lines(f);
      for (std::string& line : lines) line = line.substr(line.find(' '));
      const std::string name = f.filename().string();
      if (auto it = seen.find(name); it != seen.end()) {
        EXPECT_EQ(lines, it->second) << name << " in " << v.folder;
        ++pairs;
      } else {
        seen.emplace(name, std::move(lines));
      }
    }
  }
  EXPECT_GE(pairs, 1u);
}

}  // namespace
}  // namespace mc
