#include "format/file_io.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace mc::fmt {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  fs::path d = fs::temp_directory_path() /
               ("mc_file_io_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::create_directories(d);
  return d;
}

size_t count_files(const fs::path& d) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(AtomicFile, CommitWritesWholeFile) {
  const fs::path d = temp_dir();
  const std::string path = (d / "out.bin").string();
  const std::vector<uint8_t> bytes = {1, 2, 3, 4, 5};
  ASSERT_TRUE(write_file_atomic(path, bytes).ok());
  auto back = read_file(path);
  ASSERT_TRUE(back.ok()) << back.status().to_string();
  EXPECT_EQ(*back, bytes);
  EXPECT_EQ(count_files(d), 1u);  // no temporary left behind
  fs::remove_all(d);
}

TEST(AtomicFile, UncommittedFileLeavesNothing) {
  const fs::path d = temp_dir();
  const std::string path = (d / "partial.bin").string();
  {
    auto f = AtomicFile::create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->write("abc", 3).ok());
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(count_files(d), 0u);
  fs::remove_all(d);
}

TEST(AtomicFile, WriteAtPatchesEarlierBytes) {
  const fs::path d = temp_dir();
  const std::string path = (d / "patched.bin").string();
  auto f = AtomicFile::create(path);
  ASSERT_TRUE(f.ok());
  ASSERT_TRUE(f->write("hello world", 11).ok());
  ASSERT_TRUE(f->write_at(0, "J", 1).ok());
  EXPECT_FALSE(f->write_at(10, "xy", 2).ok());  // past the end
  ASSERT_TRUE(f->commit().ok());
  auto back = read_file(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::string(back->begin(), back->end()), "Jello world");
  fs::remove_all(d);
}

TEST(ReadFile, MissingFileIsIoErrorNamingThePath) {
  auto r = read_file("/nonexistent/dir/file.obj");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kIoError);
  EXPECT_NE(r.status().message().find("/nonexistent/dir/file.obj"), std::string::npos);
}

TEST(ReadFile, LimitIsEnforced) {
  const fs::path d = temp_dir();
  const std::string path = (d / "big.bin").string();
  ASSERT_TRUE(write_file_atomic(path, std::vector<uint8_t>(100, 7)).ok());
  auto r = read_file(path, 50);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kLimitExceeded);
  fs::remove_all(d);
}

}  // namespace
}  // namespace mc::fmt
