#pragma once
// Internal: strict reading of request JSON. Every field a request may carry is listed where it is
// read; anything else is an error naming the field and the allowed ones. Errors are collected
// (up to a cap) so one reply lists every problem of a request.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/problem.h"

namespace grasp::api::detail {

using nlohmann::json;

/// Field errors of one request, capped.
class Errors {
 public:
  explicit Errors(std::size_t cap = 20) : cap_(cap) {}
  void shape(std::string pointer, std::string detail) {
    add(std::move(pointer), std::move(detail), 400);
  }
  void value(std::string pointer, std::string detail) {
    add(std::move(pointer), std::move(detail), 422);
  }
  bool empty() const { return list_.empty(); }
  Problem problem() const { return problem_from_field_errors(list_, dropped_); }

 private:
  void add(std::string pointer, std::string detail, int status);
  std::size_t cap_;
  std::size_t dropped_ = 0;
  std::vector<FieldError> list_;
};

/// RFC 6901: base + "/" + key with '~' and '/' escaped.
std::string pointer_join(std::string_view base, std::string_view key);
std::string pointer_join(std::string_view base, std::size_t index);
/// Display form of a pointer: "/" for the root.
std::string show(std::string_view pointer);
/// JSON type name for messages: "string", "number", "array", ...
std::string type_name(const json& j);
/// A client-supplied key, quoted and cut to a sane length on a UTF-8 boundary.
std::string quote(std::string_view key);

/// Reads a number; false (and an error) for another type or a non-finite value.
bool read_number(const json& j, const std::string& pointer, Errors& errors, double& out);
/// Reads an integer (an integral number), saturated to the int range for the core to reject.
bool read_integer(const json& j, const std::string& pointer, Errors& errors, int& out);
/// Reads an array of exactly out.size() numbers; what: "an [x, y] pair", ...
bool read_numbers(const json& j, const std::string& pointer, Errors& errors, std::span<double> out,
                  std::string_view what);

/// A JSON object being read. Construction reports unknown fields; an absent object (null j)
/// reads nothing and leaves every output at its default.
class ObjectReader {
 public:
  ObjectReader(const json* j, std::string pointer, Errors& errors,
               const std::vector<std::string_view>& allowed);
  bool present() const { return obj_ != nullptr; }
  const json* find(std::string_view key) const;
  std::string pointer(std::string_view key) const { return pointer_join(pointer_, key); }
  Errors& errors() const { return *errors_; }

  /// Optional fields: true when present and read into out.
  bool number(std::string_view key, double& out) const;
  bool integer(std::string_view key, int& out) const;
  bool boolean(std::string_view key, bool& out) const;
  bool numbers(std::string_view key, std::span<double> out, std::string_view what) const;
  /// A string among choices.
  bool choice(std::string_view key, const std::vector<std::string_view>& choices,
              std::string& out) const;
  /// A nested object with its own allowed fields (absent: an absent reader).
  ObjectReader object(std::string_view key, const std::vector<std::string_view>& allowed) const;
  /// The field must be present (error otherwise); returns it or nullptr.
  const json* require(std::string_view key) const;

 private:
  const json* obj_ = nullptr;
  std::string pointer_;
  Errors* errors_;
};

/// Reconciles a value that may be given in two places: the second wins when only it is given;
/// both given with different values is an error (422).
template <typename T>
void reconcile(bool have_a, const T& a, const std::string& ptr_a, bool have_b, const T& b,
               const std::string& ptr_b, Errors& errors, T& out) {
  if (have_a && have_b && !(a == b)) {
    errors.value(
        ptr_b, show(ptr_a) + " and " + show(ptr_b) + " give different values; give the value once");
    return;
  }
  if (have_a) out = a;
  if (have_b) out = b;
}

}  // namespace grasp::api::detail
