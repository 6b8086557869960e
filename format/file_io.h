// Whole-file reading with a size limit, and atomic file writing: every output of meshcache is
// written to a temporary file beside its destination and renamed into place on success, so a
// failed run never leaves a partial file. A run stopped by SIGINT, SIGTERM or SIGHUP removes
// its temporary files too once a tool has called remove_temporary_files_on_signals() (SIGKILL
// cannot be caught: it may leave "<path>.tmp-<pid>-<n>" behind, never a partial <path>).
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

// While it lives, `path` (a file, or a directory whose files are registered after it) is
// removed if the process is stopped by a signal that remove_temporary_files_on_signals()
// handles. Does nothing before that call, so a library user without it pays nothing.
class RemoveOnSignal {
 public:
  RemoveOnSignal() = default;
  explicit RemoveOnSignal(const std::string& path);
  RemoveOnSignal(RemoveOnSignal&& other) noexcept : node_(other.node_) { other.node_ = nullptr; }
  RemoveOnSignal& operator=(RemoveOnSignal&& other) noexcept;
  RemoveOnSignal(const RemoveOnSignal&) = delete;
  RemoveOnSignal& operator=(const RemoveOnSignal&) = delete;
  ~RemoveOnSignal() { release(); }
  void release();  // the path is kept on a signal from now on

  struct Node;

 private:
  Node* node_ = nullptr;
};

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
      : file_(file),
        path_(std::move(path)),
        temp_path_(std::move(temp_path)),
        temp_on_signal_(temp_path_) {}
  void discard();

  std::FILE* file_ = nullptr;
  std::string path_;
  std::string temp_path_;
  RemoveOnSignal temp_on_signal_;
  uint64_t size_ = 0;
};

// Installs handlers for SIGINT, SIGTERM and SIGHUP (those not ignored) that remove the
// temporary files of every uncommitted AtomicFile and every live RemoveOnSignal path, newest
// first, then end the process by the same signal. The command-line tools call it first; a
// library user with handlers of its own need not.
void remove_temporary_files_on_signals();

// Writes `bytes` (or `text`) to `path` atomically.
Status write_file_atomic(const std::string& path, std::span<const uint8_t> bytes);
Status write_file_atomic(const std::string& path, std::string_view text);

}  // namespace mc::fmt
