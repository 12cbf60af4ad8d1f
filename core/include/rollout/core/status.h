#pragma once
// Expected failures are values (STYLE.md 3): a Status says what went wrong and, for bad input,
// which field. Programmer errors assert instead.
#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace rollout::core {

enum class StatusCode {
  kOk,
  kInvalidArgument,  // a parameter or option is out of its domain; `field` names it
  kNotFound,         // e.g. an unknown scenario id or state name
  kFailedPrecondition,
};

class Status {
 public:
  Status() = default;
  static Status Ok() { return Status(); }
  // `field` is the parameter's name (a vector element is "name/index"); `message` says why,
  // e.g. "must be in (0, 100] s".
  static Status Invalid(std::string field, std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message), std::move(field));
  }
  static Status NotFound(std::string field, std::string message) {
    return Status(StatusCode::kNotFound, std::move(message), std::move(field));
  }
  static Status Failed(std::string message) {
    return Status(StatusCode::kFailedPrecondition, std::move(message), {});
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  const std::string& field() const { return field_; }

 private:
  Status(StatusCode code, std::string message, std::string field)
      : code_(code), message_(std::move(message)), field_(std::move(field)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
  std::string field_;
};

// A value or the Status that explains its absence.
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Status status) : status_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    assert(!status_.ok() && "a Result built from a Status must carry an error");
  }
  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }
  T& value() & { assert(ok()); return *value_; }
  const T& value() const& { assert(ok()); return *value_; }
  T&& value() && { assert(ok()); return std::move(*value_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace rollout::core
