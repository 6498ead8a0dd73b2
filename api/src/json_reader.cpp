#include "grasp/api/json_reader.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace grasp::api::detail {
namespace {

std::string join(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The allowed name closest to key, if it is a plausible typo.
std::string_view suggestion(std::string_view key, const std::vector<std::string_view>& allowed) {
  std::string_view best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (std::string_view n : allowed) {
    const std::size_t d = edit_distance(key, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  return (best_d <= 2 && best_d < key.size()) ? best : std::string_view{};
}

std::string describe(const json& j) {
  if (j.is_string() || j.is_number() || j.is_boolean() || j.is_null()) {
    std::string text = j.dump(-1, ' ', false, json::error_handler_t::replace);
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return type_name(j) + " " + text;
  }
  return type_name(j);
}

}  // namespace

void Errors::add(std::string pointer, std::string detail, int status) {
  if (list_.size() >= cap_) {
    ++dropped_;
    return;
  }
  list_.push_back({std::move(pointer), std::move(detail), status});
}

std::string pointer_join(std::string_view base, std::string_view key) {
  std::string out(base);
  out += '/';
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string pointer_join(std::string_view base, std::size_t index) {
  return std::string(base) + "/" + std::to_string(index);
}

std::string show(std::string_view pointer) {
  return pointer.empty() ? "/" : std::string(pointer);
}

std::string type_name(const json& j) {
  if (j.is_number()) return "number";
  return j.type_name();
}

std::string quote(std::string_view key) {
  constexpr std::size_t kMax = 64;
  std::string s(key);
  if (s.size() > kMax) {
    std::size_t cut = kMax;
    while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // UTF-8 boundary
    s = s.substr(0, cut) + "...";
  }
  return "\"" + s + "\"";
}

bool read_number(const json& j, const std::string& pointer, Errors& errors, double& out) {
  if (!j.is_number()) {
    errors.shape(pointer, show(pointer) + " must be a number, got " + describe(j));
    return false;
  }
  const double v = j.get<double>();
  if (!std::isfinite(v)) {
    errors.value(pointer, show(pointer) + " overflows a double: send a finite number");
    return false;
  }
  out = v;
  return true;
}

bool read_integer(const json& j, const std::string& pointer, Errors& errors, int& out) {
  constexpr auto kMin = std::numeric_limits<int>::min();
  constexpr auto kMax = std::numeric_limits<int>::max();
  if (j.is_number_unsigned()) {
    const auto v = j.get<std::uint64_t>();
    out = v > static_cast<std::uint64_t>(kMax) ? kMax : static_cast<int>(v);
    return true;
  }
  if (j.is_number_integer()) {
    const auto v = j.get<std::int64_t>();
    out = static_cast<int>(std::clamp<std::int64_t>(v, kMin, kMax));
    return true;
  }
  const double v = j.is_number() ? j.get<double>() : 0.5;
  if (!std::isfinite(v) || std::floor(v) != v) {
    errors.shape(pointer, show(pointer) + " must be an integer, got " + describe(j));
    return false;
  }
  out = v >= kMax ? kMax : v <= kMin ? kMin : static_cast<int>(v);
  return true;
}

bool read_numbers(const json& j, const std::string& pointer, Errors& errors, std::span<double> out,
                  std::string_view what) {
  if (!j.is_array() || j.size() != out.size()) {
    std::string got = describe(j);
    if (j.is_array()) got = "an array of " + std::to_string(j.size());
    errors.shape(pointer, show(pointer) + " must be " + std::string(what) + " (an array of " +
                              std::to_string(out.size()) + " numbers), got " + got);
    return false;
  }
  bool ok = true;
  for (std::size_t k = 0; k < out.size(); ++k) {
    ok = read_number(j[k], pointer_join(pointer, k), errors, out[k]) && ok;
  }
  return ok;
}

// Unknown fields are rejected, not ignored: a misspelt field ("serch") silently ignored would
// plan with defaults the caller did not ask for.
ObjectReader::ObjectReader(const json* j, std::string pointer, Errors& errors,
                           const std::vector<std::string_view>& allowed)
    : pointer_(std::move(pointer)), errors_(&errors) {
  if (j == nullptr) return;
  if (!j->is_object()) {
    errors.shape(pointer_, show(pointer_) + " must be an object, got " + describe(*j));
    return;
  }
  obj_ = j;
  for (const auto& item : j->items()) {
    const std::string& key = item.key();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string detail = "unknown field " + quote(key) + " in " + show(pointer_);
    if (std::string_view s = suggestion(key, allowed); !s.empty()) {
      detail += " (did you mean \"" + std::string(s) + "\"?)";
    }
    detail += "; allowed fields: " + join(allowed);
    errors.shape(pointer_join(pointer_, key), detail);
  }
}

const json* ObjectReader::find(std::string_view key) const {
  if (obj_ == nullptr) return nullptr;
  const auto it = obj_->find(key);
  return it == obj_->end() ? nullptr : &*it;
}

bool ObjectReader::number(std::string_view key, double& out) const {
  const json* v = find(key);
  return v != nullptr && read_number(*v, pointer(key), *errors_, out);
}

bool ObjectReader::integer(std::string_view key, int& out) const {
  const json* v = find(key);
  return v != nullptr && read_integer(*v, pointer(key), *errors_, out);
}

bool ObjectReader::boolean(std::string_view key, bool& out) const {
  const json* v = find(key);
  if (v == nullptr) return false;
  if (!v->is_boolean()) {
    const std::string ptr = pointer(key);
    errors_->shape(ptr, show(ptr) + " must be true or false, got " + describe(*v));
    return false;
  }
  out = v->get<bool>();
  return true;
}

bool ObjectReader::numbers(std::string_view key, std::span<double> out,
                           std::string_view what) const {
  const json* v = find(key);
  return v != nullptr && read_numbers(*v, pointer(key), *errors_, out, what);
}

bool ObjectReader::choice(std::string_view key, const std::vector<std::string_view>& choices,
                          std::string& out) const {
  const json* v = find(key);
  if (v == nullptr) return false;
  const std::string ptr = pointer(key);
  if (!v->is_string()) {
    errors_->shape(
        ptr, show(ptr) + " must be a string, one of " + join(choices) + ", got " + describe(*v));
    return false;
  }
  const auto& s = v->get_ref<const std::string&>();
  if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
    errors_->shape(ptr, show(ptr) + " must be one of " + join(choices) + ", got " + quote(s));
    return false;
  }
  out = s;
  return true;
}

ObjectReader ObjectReader::object(std::string_view key,
                                  const std::vector<std::string_view>& allowed) const {
  return ObjectReader(find(key), pointer(key), *errors_, allowed);
}

const json* ObjectReader::require(std::string_view key) const {
  const json* v = find(key);
  if (v == nullptr && obj_ != nullptr) {
    errors_->shape(pointer(key), "missing required field " + show(pointer(key)));
  }
  return v;
}

}  // namespace grasp::api::detail
