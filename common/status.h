// Status and StatusOr: how every fallible operation in ERCS reports failure.
//
// A Status is ok, or carries a code and one human-readable message that names
// what is wrong and where ("snake.ercs:3: unknown node 'C' in edges of 'A'").
// Callers branch on the code (bad input against a full disk against a
// database in use); the message is for people. StatusOr<T> holds either a
// value or a non-ok Status. Both are cheap values, safe to copy between
// threads. Modelled on leveldb's Status.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "common/check.h"

namespace ercs {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // bad input: a file, a flag, a message, a value out of range
  kNotFound,         // a named thing (file, sweep, experiment, job) does not exist
  kIOError,          // the operating system or the disk failed (full disk, EIO, EACCES)
  kCorruption,       // stored data is inconsistent or unreadable
  kBusy,             // a resource is held by someone else (the ledger's writer lock)
  kInternal,         // a broken invariant reported rather than aborted on
};

// "invalid argument", "not found", ...: for logs and tests.
constexpr std::string_view StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kIOError: return "I/O error";
    case StatusCode::kCorruption: return "corruption";
    case StatusCode::kBusy: return "busy";
    case StatusCode::kInternal: return "internal";
  }
  return "unknown";
}

class [[nodiscard]] Status {
 public:
  Status() = default;  // ok
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status IOError(std::string m) { return {StatusCode::kIOError, std::move(m)}; }
  static Status Corruption(std::string m) { return {StatusCode::kCorruption, std::move(m)}; }
  static Status Busy(std::string m) { return {StatusCode::kBusy, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }
  static Status FromCode(StatusCode code, std::string m) {
    ERCS_CHECK(code != StatusCode::kOk);
    return {code, std::move(m)};
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  bool IsInvalidArgument() const { return code_ == StatusCode::kInvalidArgument; }
  bool IsNotFound() const { return code_ == StatusCode::kNotFound; }
  bool IsIOError() const { return code_ == StatusCode::kIOError; }
  bool IsCorruption() const { return code_ == StatusCode::kCorruption; }
  bool IsBusy() const { return code_ == StatusCode::kBusy; }
  bool IsInternal() const { return code_ == StatusCode::kInternal; }

  // The same code with "<context>: " before the message; ok stays ok.
  Status WithContext(std::string_view context) const {
    if (ok()) return *this;
    return {code_, std::string(context) + ": " + message_};
  }
  // "not found: <message>"; "ok" when ok.
  std::string ToString() const {
    return ok() ? std::string("ok") : std::string(StatusCodeName(code_)) + ": " + message_;
  }

 private:
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return Status(); }

template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : v_(std::move(status)) {  // NOLINT
    ERCS_CHECK_MSG(!std::get<Status>(v_).ok(), "StatusOr built from an ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  Status status() const { return ok() ? Status() : std::get<Status>(v_); }
  const T& value() const& { ERCS_CHECK_MSG(ok(), "value() of a failed StatusOr"); return std::get<T>(v_); }
  T& value() & { ERCS_CHECK_MSG(ok(), "value() of a failed StatusOr"); return std::get<T>(v_); }
  T&& value() && { ERCS_CHECK_MSG(ok(), "value() of a failed StatusOr"); return std::get<T>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace ercs
