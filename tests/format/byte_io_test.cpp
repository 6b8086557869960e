// Tests of format/byte_io.h: memory and file sinks and sources.
#include "format/byte_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

namespace mc::fmt {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("mc_byte_io_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

TEST(MemorySink, WritesAndPatches) {
  MemorySink sink;
  const uint8_t a[] = {1, 2, 3, 4};
  ASSERT_TRUE(sink.write(a, 4).ok());
  const uint8_t b[] = {9, 9};
  ASSERT_TRUE(sink.write_at(1, b, 2).ok());
  EXPECT_EQ(sink.bytes(), (std::vector<uint8_t>{1, 9, 9, 4}));
  EXPECT_EQ(sink.size(), 4u);
  EXPECT_FALSE(sink.write_at(3, b, 2).ok());  // past the end
}

TEST(MemorySource, ReadsInsideAndRejectsOutside) {
  MemorySource src(std::vector<uint8_t>{5, 6, 7});
  uint8_t out[3] = {};
  ASSERT_TRUE(src.read_at(1, out, 2).ok());
  EXPECT_EQ(out[0], 6);
  EXPECT_EQ(out[1], 7);
  EXPECT_EQ(src.read_at(2, out, 2).code(), StatusCode::kCorruptStream);
  EXPECT_EQ(src.read_at(UINT64_MAX, out, 1).code(), StatusCode::kCorruptStream);
  EXPECT_TRUE(src.read_at(3, out, 0).ok());
}

TEST(MemorySource, MovedOwnedSourceKeepsItsBytes) {
  MemorySource a(std::vector<uint8_t>{1, 2});
  MemorySource b(std::move(a));
  uint8_t out[2] = {};
  ASSERT_TRUE(b.read_at(0, out, 2).ok());
  EXPECT_EQ(out[1], 2);
  const std::vector<uint8_t> outside = {3, 4};
  MemorySource v = MemorySource::view(outside);
  ASSERT_TRUE(v.read_at(0, out, 2).ok());
  EXPECT_EQ(out[0], 3);
}

TEST(FileSinkAndSource, RoundTripThroughAFile) {
  const std::string path = temp_path("round_trip");
  {
    auto sink = AtomicFileSink::create(path);
    ASSERT_TRUE(sink.ok()) << sink.status().to_string();
    const uint8_t data[] = {10, 20, 30, 40, 50};
    ASSERT_TRUE(sink->write(data, 5).ok());
    const uint8_t patch = 99;
    ASSERT_TRUE(sink->write_at(0, &patch, 1).ok());
    EXPECT_FALSE(std::filesystem::exists(path));  // not yet committed
    ASSERT_TRUE(sink->commit().ok());
  }
  auto src = FileSource::open(path);
  ASSERT_TRUE(src.ok()) << src.status().to_string();
  EXPECT_EQ((*src)->size(), 5u);
  uint8_t out[2] = {};
  ASSERT_TRUE((*src)->read_at(0, out, 2).ok());
  EXPECT_EQ(out[0], 99);
  EXPECT_EQ(out[1], 20);
  EXPECT_EQ((*src)->read_at(4, out, 2).code(), StatusCode::kCorruptStream);
  std::filesystem::remove(path);
}

TEST(FileSinkAndSource, UncommittedSinkLeavesNoFile) {
  const std::string path = temp_path("uncommitted");
  {
    auto sink = AtomicFileSink::create(path);
    ASSERT_TRUE(sink.ok());
    const uint8_t data[] = {1};
    ASSERT_TRUE(sink->write(data, 1).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(FileSource, MissingFileIsAnIoError) {
  auto src = FileSource::open(temp_path("does_not_exist"));
  EXPECT_EQ(src.status().code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace mc::fmt
