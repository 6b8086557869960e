// In-memory and file ByteSink / ByteSource implementations (see byte_io.h).
#include "format/byte_io.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mc::fmt {
namespace {

Status read_past_end(uint64_t offset, size_t n, uint64_t size) {
  return corrupt_stream("read of " + std::to_string(n) + " bytes at offset " +
                        std::to_string(offset) + " runs past the end of the " +
                        std::to_string(size) + "-byte stream");
}

bool in_bounds(uint64_t offset, size_t n, uint64_t size) {
  return offset <= size && n <= size - offset;
}

}  // namespace

Status MemorySink::write(const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  bytes_.insert(bytes_.end(), p, p + size);
  return Status();
}

Status MemorySink::write_at(uint64_t offset, const void* data, size_t size) {
  if (!in_bounds(offset, size, bytes_.size()))
    return internal_error("MemorySink::write_at past the end");
  if (size) std::memcpy(bytes_.data() + offset, data, size);
  return Status();
}

StatusOr<AtomicFileSink> AtomicFileSink::create(const std::string& path) {
  MC_ASSIGN_OR_RETURN(AtomicFile file, AtomicFile::create(path));
  return AtomicFileSink(std::move(file));
}

MemorySource::MemorySource(MemorySource&& other) noexcept {
  const bool owns = other.view_.data() == other.owned_.data();
  owned_ = std::move(other.owned_);
  view_ = owns ? std::span<const uint8_t>(owned_) : other.view_;
  other.view_ = {};
}

Status MemorySource::read_at(uint64_t offset, void* dst, size_t n) {
  if (!in_bounds(offset, n, view_.size())) return read_past_end(offset, n, view_.size());
  if (n) std::memcpy(dst, view_.data() + offset, n);
  return Status();
}

StatusOr<std::unique_ptr<FileSource>> FileSource::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error(path + ": cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return io_error(path + ": not a regular file");
  }
  return std::unique_ptr<FileSource>(new FileSource(fd, path, uint64_t(st.st_size)));
}

FileSource::~FileSource() {
  if (fd_ >= 0) ::close(fd_);
}

Status FileSource::read_at(uint64_t offset, void* dst, size_t n) {
  if (!in_bounds(offset, n, size_)) return read_past_end(offset, n, size_);
  auto* p = static_cast<uint8_t*>(dst);
  while (n > 0) {
    const ssize_t got = ::pread(fd_, p, n, off_t(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return io_error(path_ + ": read failed: " + std::strerror(errno));
    if (got == 0) return io_error(path_ + ": file shrank while being read");
    p += got;
    n -= size_t(got);
    offset += uint64_t(got);
  }
  return Status();
}

}  // namespace mc::fmt
