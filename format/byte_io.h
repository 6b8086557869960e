// Where a .mcs stream is written to and read from: ByteSink (append, and patch bytes already
// written) and ByteSource (random-access reads of a stream of known size), with in-memory and
// file implementations. A FileSource reads with pread() and never loads the whole file.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "base/status.h"
#include "format/file_io.h"

namespace mc::fmt {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual Status write(const void* data, size_t size) = 0;
  // Overwrites `size` bytes already written, starting at `offset`.
  virtual Status write_at(uint64_t offset, const void* data, size_t size) = 0;
  virtual uint64_t size() const = 0;
};

class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual uint64_t size() const = 0;
  // Reads exactly `n` bytes at `offset`; fails (kCorruptStream) when they are not all there.
  virtual Status read_at(uint64_t offset, void* dst, size_t n) = 0;
};

// Collects the stream in memory.
class MemorySink final : public ByteSink {
 public:
  Status write(const void* data, size_t size) override;
  Status write_at(uint64_t offset, const void* data, size_t size) override;
  uint64_t size() const override { return bytes_.size(); }

  const std::vector<uint8_t>& bytes() const { return bytes_; }
  std::vector<uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<uint8_t> bytes_;
};

// Writes to a temporary file that commit() renames into place (see AtomicFile); destroying an
// uncommitted sink removes the temporary file.
class AtomicFileSink final : public ByteSink {
 public:
  static StatusOr<AtomicFileSink> create(const std::string& path);
  explicit AtomicFileSink(AtomicFile file) : file_(std::move(file)) {}

  Status write(const void* data, size_t size) override { return file_.write(data, size); }
  Status write_at(uint64_t offset, const void* data, size_t size) override {
    return file_.write_at(offset, data, size);
  }
  uint64_t size() const override { return file_.size(); }
  Status commit() { return file_.commit(); }

 private:
  AtomicFile file_;
};

// Reads from bytes in memory, either owned or viewed (a view must outlive the source).
class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::vector<uint8_t> bytes)
      : owned_(std::move(bytes)), view_(owned_) {}
  static MemorySource view(std::span<const uint8_t> bytes) { return MemorySource(bytes); }

  MemorySource(MemorySource&& other) noexcept;
  MemorySource& operator=(MemorySource&&) = delete;
  MemorySource(const MemorySource&) = delete;
  MemorySource& operator=(const MemorySource&) = delete;

  uint64_t size() const override { return view_.size(); }
  Status read_at(uint64_t offset, void* dst, size_t n) override;

 private:
  explicit MemorySource(std::span<const uint8_t> bytes) : view_(bytes) {}

  std::vector<uint8_t> owned_;
  std::span<const uint8_t> view_;
};

// Reads from an open file with pread(); the size is taken when the file is opened.
class FileSource final : public ByteSource {
 public:
  static StatusOr<std::unique_ptr<FileSource>> open(const std::string& path);
  ~FileSource() override;
  FileSource(const FileSource&) = delete;
  FileSource& operator=(const FileSource&) = delete;

  uint64_t size() const override { return size_; }
  Status read_at(uint64_t offset, void* dst, size_t n) override;

 private:
  FileSource(int fd, std::string path, uint64_t size)
      : fd_(fd), path_(std::move(path)), size_(size) {}

  int fd_ = -1;
  std::string path_;
  uint64_t size_ = 0;
};

}  // namespace mc::fmt
