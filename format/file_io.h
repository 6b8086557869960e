// Whole-file reading with a size limit, and atomic file writing: every output of meshcache is
// written to a temporary file beside its destination and renamed into place on success, so a
// failed run never leaves a partial file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"

namespace mc::fmt {

// Reads a whole file. Fails with kIoError when it cannot be read and kLimitExceeded when it
// is larger than `max_bytes`.
StatusOr<std::vector<uint8_t>> read_file(const std::string& path,
                                         uint64_t max_bytes = uint64_t(1) << 32);

// A file being written: bytes go to "<path>.tmp-<pid>-<n>"; commit() flushes, closes and
// renames it to `path`. Destroying an uncommitted AtomicFile removes the temporary file.
class AtomicFile {
 public:
  static StatusOr<AtomicFile> create(const std::string& path);
  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&& other) noexcept;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();

  Status write(const void* data, size_t size);
  Status write(std::span<const uint8_t> bytes) { return write(bytes.data(), bytes.size()); }
  // Overwrites bytes already written at `offset` (for headers patched at the end).
  Status write_at(uint64_t offset, const void* data, size_t size);
  uint64_t size() const { return size_; }
  Status commit();

 private:
  AtomicFile(std::FILE* file, std::string path, std::string temp_path)
      : file_(file), path_(std::move(path)), temp_path_(std::move(temp_path)) {}
  void discard();

  std::FILE* file_ = nullptr;
  std::string path_;
  std::string temp_path_;
  uint64_t size_ = 0;
};

// Writes `bytes` (or `text`) to `path` atomically.
Status write_file_atomic(const std::string& path, std::span<const uint8_t> bytes);
Status write_file_atomic(const std::string& path, std::string_view text);

}  // namespace mc::fmt
