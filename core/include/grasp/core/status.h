#pragma once
/// Status values for bad input (OMPL PlannerStatus / cpp-httplib Result style).
/// The core never throws for bad request data: it returns an Error.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace grasp {

enum class ErrorCode {
  kInvalidArgument,   ///< a field is out of range, NaN, or inconsistent
  kDegenerateObject,  ///< fewer than 3 distinct vertices, zero area, ...
  kObjectTooLarge,    ///< the hand cannot wrap the object
  kObjectTooSmall,    ///< the object is smaller than the raster can represent
  kCancelled,         ///< the deadline or stop predicate fired
};

/// Stable machine-readable name of a code ("invalid_argument", ...).
inline const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid_argument";
    case ErrorCode::kDegenerateObject:
      return "degenerate_object";
    case ErrorCode::kObjectTooLarge:
      return "object_too_large";
    case ErrorCode::kObjectTooSmall:
      return "object_too_small";
    case ErrorCode::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

struct Error {
  ErrorCode code;
  std::string message;  ///< tells the caller what to fix
};

/// A value or an error: a minimal stand-in for C++23 std::expected. The core's results carry an
/// Error; api::ApiResult (an api::Problem) and the client's ClientResult (a ClientError) are this
/// template with their own error type.
template <typename T, typename E = Error>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(E error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  /// The error; only when !ok().
  const E& error() const { return std::get<E>(v_); }

 private:
  std::variant<T, E> v_;
};

/// What a validate() returns: empty when valid, else the Error. (Not api::Problem, the RFC 9457
/// answer the API builds from an Error.)
using MaybeError = std::optional<Error>;

}  // namespace grasp
