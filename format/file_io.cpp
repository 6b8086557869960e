#include "format/file_io.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <new>

namespace mc::fmt {

struct RemoveOnSignal::Node {
  std::atomic<bool> live{true};
  Node* next = nullptr;
  char* path = nullptr;  // malloc'd copy, never freed (nor is the node)
};

namespace {

std::string errno_text() { return std::strerror(errno); }

// The paths a signal handler removes: a list that grows only at its head, whose nodes are
// never freed, so a handler may walk it at any moment. A node's path does not change; `live`
// says whether it is still to be removed. Nodes are made only after the handlers are
// installed, one per path registered (a tool's outputs: a few bytes each).
std::atomic<bool> g_handlers_installed{false};
std::atomic<RemoveOnSignal::Node*> g_cleanup_head{nullptr};

extern "C" void remove_paths_and_reraise(int signal_number) {
  for (RemoveOnSignal::Node* n = g_cleanup_head.load(); n; n = n->next)
    if (n->live.load() && ::unlink(n->path) != 0) ::rmdir(n->path);
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

}  // namespace

RemoveOnSignal::RemoveOnSignal(const std::string& path) {
  if (!g_handlers_installed.load()) return;
  char* copy = static_cast<char*>(std::malloc(path.size() + 1));
  Node* node = copy ? new (std::nothrow) Node : nullptr;
  if (!node) {  // not tracked: still removed by its owner, only not on a signal
    std::free(copy);
    return;
  }
  std::memcpy(copy, path.c_str(), path.size() + 1);
  node->path = copy;
  node_ = node;
  node_->next = g_cleanup_head.load();
  while (!g_cleanup_head.compare_exchange_weak(node_->next, node_)) {
  }
}

RemoveOnSignal& RemoveOnSignal::operator=(RemoveOnSignal&& other) noexcept {
  if (this != &other) {
    release();
    node_ = other.node_;
    other.node_ = nullptr;
  }
  return *this;
}

void RemoveOnSignal::release() {
  if (node_) node_->live.store(false);
  node_ = nullptr;
}

void remove_temporary_files_on_signals() {
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    if (::sigaction(signal_number, nullptr, &current) != 0) continue;
    if (current.sa_handler == SIG_IGN) continue;  // e.g. SIGHUP under nohup
    struct sigaction action {};
    action.sa_handler = remove_paths_and_reraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    ::sigaction(signal_number, &action, nullptr);
  }
  g_handlers_installed.store(true);
}

StatusOr<std::vector<uint8_t>> read_file(const std::string& path, uint64_t max_bytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return io_error(path + ": cannot open: " + errno_text());
  std::vector<uint8_t> bytes;
  if (std::fseek(f, 0, SEEK_END) == 0) {
    const long end = std::ftell(f);
    if (end > 0 && uint64_t(end) > max_bytes) {
      std::fclose(f);
      return limit_exceeded(path + ": file is " + std::to_string(end) + " bytes, limit " +
                            std::to_string(max_bytes));
    }
    if (end > 0) bytes.reserve(size_t(end));
    std::rewind(f);
  }
  uint8_t buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, f)) > 0) {
    if (bytes.size() + n > max_bytes) {
      std::fclose(f);
      return limit_exceeded(path + ": file exceeds the limit of " + std::to_string(max_bytes) +
                            " bytes");
    }
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return io_error(path + ": read error");
  return bytes;
}

StatusOr<AtomicFile> AtomicFile::create(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  std::string temp =
      path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) return io_error(path + ": cannot create: " + errno_text());
  return AtomicFile(f, path, std::move(temp));
}

AtomicFile::AtomicFile(AtomicFile&& other) noexcept
    : file_(other.file_),
      path_(std::move(other.path_)),
      temp_path_(std::move(other.temp_path_)),
      temp_on_signal_(std::move(other.temp_on_signal_)),
      size_(other.size_) {
  other.file_ = nullptr;
}

AtomicFile& AtomicFile::operator=(AtomicFile&& other) noexcept {
  if (this != &other) {
    discard();
    file_ = other.file_;
    path_ = std::move(other.path_);
    temp_path_ = std::move(other.temp_path_);
    temp_on_signal_ = std::move(other.temp_on_signal_);
    size_ = other.size_;
    other.file_ = nullptr;
  }
  return *this;
}

AtomicFile::~AtomicFile() { discard(); }

void AtomicFile::discard() {
  if (!file_) return;
  std::fclose(file_);
  file_ = nullptr;
  std::remove(temp_path_.c_str());
  temp_on_signal_.release();
}

Status AtomicFile::write(const void* data, size_t size) {
  if (!file_) return internal_error(path_ + ": write after commit");
  if (size && std::fwrite(data, 1, size, file_) != size)
    return io_error(path_ + ": write failed: " + errno_text());
  size_ += size;
  return Status();
}

Status AtomicFile::write_at(uint64_t offset, const void* data, size_t size) {
  if (!file_) return internal_error(path_ + ": write after commit");
  if (offset + size > size_) return internal_error(path_ + ": write_at past the end");
  if (std::fseek(file_, long(offset), SEEK_SET) != 0 ||
      std::fwrite(data, 1, size, file_) != size || std::fseek(file_, 0, SEEK_END) != 0)
    return io_error(path_ + ": write failed: " + errno_text());
  return Status();
}

Status AtomicFile::commit() {
  if (!file_) return internal_error(path_ + ": commit twice");
  const bool flushed = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    std::remove(temp_path_.c_str());
    temp_on_signal_.release();
    return io_error(path_ + ": write failed: " + errno_text());
  }
  std::error_code ec;
  std::filesystem::rename(temp_path_, path_, ec);
  if (ec) std::remove(temp_path_.c_str());
  temp_on_signal_.release();
  if (ec) return io_error(path_ + ": cannot rename into place: " + ec.message());
  return Status();
}

Status write_file_atomic(const std::string& path, std::span<const uint8_t> bytes) {
  MC_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::create(path));
  MC_RETURN_IF_ERROR(file.write(bytes));
  return file.commit();
}

Status write_file_atomic(const std::string& path, std::string_view text) {
  return write_file_atomic(
      path, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace mc::fmt
