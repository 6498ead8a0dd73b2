#include "grasp/api/problem.h"

#include <algorithm>

namespace grasp::api {
namespace {

std::string title_of(std::string_view slug) {
  struct Entry {
    std::string_view slug, title;
  };
  static constexpr Entry kTitles[] = {
      {"malformed-json", "Request body is not valid JSON"},
      {"invalid-request", "Request does not match the API schema"},
      {"invalid-argument", "Request value is out of range or inconsistent"},
      {"degenerate-object", "Object contour is degenerate"},
      {"object-too-large", "Object is too large for the hand"},
      {"object-too-small", "Object is too small to plan"},
      {"cancelled", "Planning was cancelled"},
      {"internal-error", "Internal error"},
  };
  for (const Entry& e : kTitles) {
    if (e.slug == slug) return std::string(e.title);
  }
  return "Error";
}

}  // namespace

Problem make_problem(int status, std::string_view slug, std::string detail, std::string pointer) {
  Problem p;
  p.status = status;
  p.type = std::string(kProblemTypeBase) + std::string(slug);
  p.title = title_of(slug);
  p.detail = std::move(detail);
  p.pointer = std::move(pointer);
  return p;
}

std::string_view problem_slug(const Problem& p) {
  std::string_view t = p.type;
  if (t.substr(0, kProblemTypeBase.size()) == kProblemTypeBase)
    t.remove_prefix(kProblemTypeBase.size());
  return t;
}

int http_status(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kDegenerateObject:
    case ErrorCode::kObjectTooLarge:
    case ErrorCode::kObjectTooSmall:
      return 422;
    case ErrorCode::kCancelled:
      return 503;
  }
  return 500;
}

std::string problem_slug(ErrorCode code) {
  std::string s = error_code_name(code);
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

Problem problem_from_error(const Error& error, std::string pointer) {
  Problem p =
      make_problem(http_status(error.code), problem_slug(error.code), error.message, pointer);
  if (!p.pointer.empty()) p.errors.push_back({p.pointer, p.detail, p.status});
  return p;
}

Problem problem_from_field_errors(std::vector<FieldError> errors, std::size_t dropped) {
  const bool shape = std::any_of(errors.begin(), errors.end(),
                                 [](const FieldError& e) { return e.status == 400; });
  // The headline is the first error of the problem's own kind.
  const auto first = std::find_if(errors.begin(), errors.end(), [&](const FieldError& e) {
    return e.status == (shape ? 400 : 422);
  });
  std::string detail = first->detail;
  const std::size_t more = errors.size() - 1 + dropped;
  if (more > 0) {
    detail += " (and " + std::to_string(more) + " more error" + (more == 1 ? "" : "s") + ")";
  }
  Problem p = shape ? make_problem(400, "invalid-request", detail, first->pointer)
                    : make_problem(422, "invalid-argument", detail, first->pointer);
  p.errors = std::move(errors);
  return p;
}

nlohmann::json to_json(const Problem& p) {
  nlohmann::json j = {
      {"type", p.type}, {"title", p.title}, {"status", p.status}, {"detail", p.detail}};
  if (!p.pointer.empty()) j["pointer"] = p.pointer;
  if (!p.errors.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const FieldError& e : p.errors)
      list.push_back({{"pointer", e.pointer}, {"detail", e.detail}});
    j["errors"] = std::move(list);
  }
  return j;
}

}  // namespace grasp::api
