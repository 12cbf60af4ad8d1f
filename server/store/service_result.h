#pragma once
// The server domain's expected failures as values (STYLE.md 3). Every function of store/, jobs/
// and stream/ that can fail for a reason outside the program returns a ServiceResult; the HTTP
// layer maps ServiceError::Kind to a status code in ONE place (net/problem.cc):
//   kInvalid -> 422 (400 for malformed JSON is decided by the parser), kNotFound -> 404,
//   kConflict -> 409, kQueueFull -> 429 (or 503), kUnavailable -> 503, kInternal -> 500.
// kInternal is only for broken invariants and store corruption, never for bad input.
#include <cassert>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace rollout::server {

// One offending input of a RunService call: which one, and why. `pointer` is a JSON pointer
// (RFC 6901) into the request the call's argument was parsed from ("/params/rho_n", "/set/x",
// "/channels"); the handlers pass it on as the problem's pointer.
struct FieldError {
  std::string pointer;
  std::string message;
};

struct ServiceError {
  enum class Kind { kInvalid, kNotFound, kConflict, kQueueFull, kUnavailable, kInternal };
  Kind kind = Kind::kInternal;
  std::string message;                  // one human sentence (the problem's `detail`)
  std::vector<FieldError> errors;
  // kInvalid from a RunStore, which knows no request: the member of its argument at fault
  // ("limit", "summary_key", "every", "max_values"). The handler that built the argument maps it
  // to the request's pointer.
  std::string argument;

  static ServiceError Invalid(std::string message, std::vector<FieldError> errors = {}) {
    return {Kind::kInvalid, std::move(message), std::move(errors), {}};
  }
  // A RunStore's refusal of one argument member: "<argument> <message>".
  static ServiceError InvalidArgument(std::string argument, const std::string& message) {
    std::string detail = argument + " " + message;
    return {Kind::kInvalid, std::move(detail), {}, std::move(argument)};
  }
  // Convenience: one offending field.
  static ServiceError InvalidField(std::string pointer, std::string message) {
    std::string detail = pointer + ": " + message;
    return {Kind::kInvalid, std::move(detail), {{std::move(pointer), std::move(message)}}, {}};
  }
  static ServiceError NotFound(std::string message) { return Of(Kind::kNotFound, std::move(message)); }
  static ServiceError Conflict(std::string message) { return Of(Kind::kConflict, std::move(message)); }
  static ServiceError QueueFull(std::string message) { return Of(Kind::kQueueFull, std::move(message)); }
  static ServiceError Unavailable(std::string message) {
    return Of(Kind::kUnavailable, std::move(message));
  }
  static ServiceError Internal(std::string message) { return Of(Kind::kInternal, std::move(message)); }
  static ServiceError Of(Kind kind, std::string message) { return {kind, std::move(message), {}, {}}; }
};

const char* ToString(ServiceError::Kind kind);  // "invalid", "not_found", "conflict", ...

// "Nothing to return" for ServiceResult<Done>.
struct Done {};

// A value or the ServiceError that explains its absence.
template <class T>
class ServiceResult {
 public:
  ServiceResult(T value) : v_(std::move(value)) {}             // NOLINT(google-explicit-constructor)
  ServiceResult(ServiceError error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  T& value() & { assert(ok()); return std::get<0>(v_); }
  const T& value() const& { assert(ok()); return std::get<0>(v_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(v_)); }
  const ServiceError& error() const { assert(!ok()); return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, ServiceError> v_;
};

}  // namespace rollout::server
