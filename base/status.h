// Status and StatusOr<T>: how every layer of meshcache reports failure.
//
// Failures cross every API as values carrying a code and a message a user can act on (the
// Draco/Abseil pattern); exceptions never leave a library function. `assert` is kept for
// programmer errors only. The codes map one-to-one onto the tools' exit codes (see
// tool_exit_code) and are documented in README.md.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace mc {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // the caller passed a bad option or value
  kIoError,             // a file could not be opened, read or written
  kBadInput,            // an input mesh file is malformed
  kCorruptStream,       // a .mcs stream is truncated, bit-flipped or inconsistent
  kUnsupportedVersion,  // a .mcs stream uses a major version or must-understand chunk we lack
  kLimitExceeded,       // a stream asks for more memory or elements than the set limits
  kInternal,            // a bug or a failure inside a dependency
};

// Short stable name of a code ("corrupt_stream"), used in messages and JSON.
constexpr std::string_view status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid_argument";
    case StatusCode::kIoError: return "io_error";
    case StatusCode::kBadInput: return "bad_input";
    case StatusCode::kCorruptStream: return "corrupt_stream";
    case StatusCode::kUnsupportedVersion: return "unsupported_version";
    case StatusCode::kLimitExceeded: return "limit_exceeded";
    case StatusCode::kInternal: return "internal";
  }
  return "unknown";
}

// Exit code of the command-line tools for a failed status: 1 usage, 2 bad input (including
// unreadable files), 3 corrupt or unsupported stream, 4 internal error.
constexpr int tool_exit_code(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return 0;
    case StatusCode::kInvalidArgument: return 1;
    case StatusCode::kIoError:
    case StatusCode::kBadInput: return 2;
    case StatusCode::kCorruptStream:
    case StatusCode::kUnsupportedVersion:
    case StatusCode::kLimitExceeded: return 3;
    case StatusCode::kInternal: return 4;
  }
  return 4;
}

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status ok_status() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "corrupt_stream: frame 3: chunk CRC mismatch"
  std::string to_string() const {
    if (ok()) return "ok";
    return std::string(status_code_name(code_)) + ": " + message_;
  }

  // Returns a copy whose message is prefixed with `context: ` (e.g. a file name).
  Status with_context(std::string_view context) const {
    if (ok()) return *this;
    return Status(code_, std::string(context) + ": " + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status invalid_argument(std::string message) {
  return {StatusCode::kInvalidArgument, std::move(message)};
}
inline Status io_error(std::string message) { return {StatusCode::kIoError, std::move(message)}; }
inline Status bad_input(std::string message) {
  return {StatusCode::kBadInput, std::move(message)};
}
inline Status corrupt_stream(std::string message) {
  return {StatusCode::kCorruptStream, std::move(message)};
}
inline Status unsupported_version(std::string message) {
  return {StatusCode::kUnsupportedVersion, std::move(message)};
}
inline Status limit_exceeded(std::string message) {
  return {StatusCode::kLimitExceeded, std::move(message)};
}
inline Status internal_error(std::string message) {
  return {StatusCode::kInternal, std::move(message)};
}

// Either a value or a non-ok Status.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    assert(!status_.ok() && "StatusOr built from an ok Status has no value");
    if (status_.ok()) status_ = internal_error("StatusOr built from an ok Status");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  T& value() & {
    assert(ok());
    return *value_;
  }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace mc

#define MC_STATUS_CONCAT_INNER(a, b) a##b
#define MC_STATUS_CONCAT(a, b) MC_STATUS_CONCAT_INNER(a, b)

// Returns from the enclosing function when `expr` (a Status) is not ok.
#define MC_RETURN_IF_ERROR(expr)                     \
  do {                                               \
    ::mc::Status mc_status_tmp_ = (expr);            \
    if (!mc_status_tmp_.ok()) return mc_status_tmp_; \
  } while (false)

// `MC_ASSIGN_OR_RETURN(auto x, f());` declares x from a StatusOr or returns its error.
#define MC_ASSIGN_OR_RETURN(lhs, expr) \
  MC_ASSIGN_OR_RETURN_IMPL(MC_STATUS_CONCAT(mc_statusor_, __LINE__), lhs, expr)
#define MC_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                             \
  if (!tmp.ok()) return tmp.status();            \
  lhs = std::move(tmp).value()
