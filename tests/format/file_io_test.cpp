#include "format/file_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace mc::fmt {
namespace {

namespace fs = std::filesystem;

// A folder of this test's own: ctest runs each test in its own process, several at once, and
// the tests count the files in their folder (gtest's random seed, 0 in every process, made them
// share one, and one test's files failed another's count).
fs::path temp_dir() {
  fs::path d =
      fs::temp_directory_path() / ("mc_file_io_test_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(d);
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

// A run stopped by Ctrl-C or kill leaves neither the output nor its temporary file, nor the
// files it registered, and still ends by the signal (so a shell sees an interrupted command,
// not a success).
TEST(AtomicFileDeathTest, SignalRemovesTemporaryFiles) {
  const fs::path d = temp_dir();
  const std::string path = (d / "interrupted.mcs").string();
  for (const int signal_number : {SIGINT, SIGTERM}) {
    EXPECT_EXIT(
        {
          remove_temporary_files_on_signals();
          auto first = AtomicFile::create(path);
          auto second = AtomicFile::create(path + ".json");
          if (!first.ok() || !second.ok() || !first->write("partial", 7).ok()) std::_Exit(3);
          // A staging folder and a finished file in it (mcdec's frames before they move).
          const fs::path staging = d / ".staging";
          fs::create_directories(staging);
          RemoveOnSignal staging_on_signal(staging.string());
          if (!write_file_atomic((staging / "frame_0.ply").string(), "ply\n").ok()) std::_Exit(5);
          RemoveOnSignal frame_on_signal((staging / "frame_0.ply").string());
          std::raise(signal_number);
          std::_Exit(4);  // not reached: the handler ends the process by the signal
        },
        ::testing::KilledBySignal(signal_number), "");
    EXPECT_EQ(count_files(d), 0u) << "signal " << signal_number;
  }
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
