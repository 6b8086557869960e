// Golden streams: every .mcs file under corpus/golden/v1.0/ must decode, forever, to meshes
// whose counts and checksums are recorded in corpus/golden/v1.0/checksums.txt
// ("<file> <frame> <vertices> <triangles> <crc32c of positions then triangles, hex>").
//
// To add a golden stream: encode it with a released mcenc, put it in the folder, and run this
// test once with MC_WRITE_GOLDEN_CHECKSUMS=1 to rewrite checksums.txt; review the diff. Never
// rewrite the checksums of an existing file: a change there means old streams broke.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "codec/decoder.h"
#include "format/crc32c.h"

namespace mc {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(MC_SOURCE_DIR) / "corpus" / "golden" / "v1.0";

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

std::vector<fs::path> golden_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kGoldenDir))
    if (e.path().extension() == ".mcs") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Golden, EveryGoldenStreamDecodesToItsRecordedChecksums) {
  ASSERT_TRUE(fs::exists(kGoldenDir)) << kGoldenDir;
  const std::vector<fs::path> files = golden_files();
  ASSERT_GE(files.size(), 2u) << "golden streams are missing";
  std::vector<std::string> actual;
  for (const fs::path& f : files)
    for (std::string& line : decode_lines(f)) actual.push_back(std::move(line));

  const fs::path checksums = kGoldenDir / "checksums.txt";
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
  EXPECT_EQ(actual, expected);
}

}  // namespace
}  // namespace mc
