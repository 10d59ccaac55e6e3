// Status and Result<T>: how fallible operations at the edges report failure.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace virep {

/// Error categories. Few on purpose; the message carries the detail. The same enum is used on
/// the wire when errors are reported to clients.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,
  kNotFound,
  kIoError,
  kCorruption,
  kUnavailable,
  kResourceExhausted,
  kInternal,
};

/// The outcome of an operation: success (cheap, no allocation) or a code and a message.
/// Thread safety: immutable once built; safe to share between threads.
class [[nodiscard]] Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string msg) {
    return Status(StatusCode::kInvalidArgument, std::move(msg));
  }
  static Status NotFound(std::string msg) { return Status(StatusCode::kNotFound, std::move(msg)); }
  static Status IoError(std::string msg) { return Status(StatusCode::kIoError, std::move(msg)); }
  static Status Corruption(std::string msg) {
    return Status(StatusCode::kCorruption, std::move(msg));
  }
  static Status Unavailable(std::string msg) {
    return Status(StatusCode::kUnavailable, std::move(msg));
  }
  static Status ResourceExhausted(std::string msg) {
    return Status(StatusCode::kResourceExhausted, std::move(msg));
  }
  static Status Internal(std::string msg) { return Status(StatusCode::kInternal, std::move(msg)); }

  bool ok() const { return rep_ == nullptr; }
  StatusCode code() const { return rep_ ? rep_->code : StatusCode::kOk; }
  const std::string& message() const;
  /// "InvalidArgument: <message>", or "OK".
  std::string ToString() const;

  /// Returns a copy whose message is prefixed with `context` and ": ".
  Status WithContext(const std::string& context) const;

 private:
  struct Rep {
    StatusCode code;
    std::string message;
  };
  Status(StatusCode code, std::string msg)
      : rep_(std::make_shared<const Rep>(Rep{code, std::move(msg)})) {}
  // Shared and immutable, so copies are cheap; null means OK.
  std::shared_ptr<const Rep> rep_;
};

/// A value or a Status (like absl::StatusOr). Accessing the value of an error Result throws.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : data_(std::move(value)) {}  // NOLINT: implicit by design.
  Result(Status status) : data_(std::move(status)) {  // NOLINT: implicit by design.
    if (std::get<Status>(data_).ok()) data_ = Status::Internal("Result built from an OK status");
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(data_); }

  /// @throws std::exception if !ok().
  T& value() & {
    CheckOk();
    return std::get<T>(data_);
  }
  const T& value() const& {
    CheckOk();
    return std::get<T>(data_);
  }
  T&& value() && {
    CheckOk();
    return std::get<T>(std::move(data_));
  }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  void CheckOk() const;
  std::variant<T, Status> data_;
};

[[noreturn]] void ThrowBadResultAccess(const Status& status);

template <typename T>
void Result<T>::CheckOk() const {
  if (!ok()) ThrowBadResultAccess(std::get<Status>(data_));
}

}  // namespace virep

/// Returns early from the enclosing function if `expr` (a Status) is not OK.
#define VIREP_RETURN_IF_ERROR(expr)            \
  do {                                         \
    ::virep::Status virep_status_ = (expr);    \
    if (!virep_status_.ok()) return virep_status_; \
  } while (false)
