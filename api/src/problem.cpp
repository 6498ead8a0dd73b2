#include "grasp/api/problem.h"

#include <algorithm>
#include <cstdint>

namespace grasp::api {
namespace {

// clang-format off
constexpr ProblemType kProblemTypes[] = {
    {"bad-request", 400, "Bad request",
     "The HTTP request itself is broken: too many header fields, two Content-Length headers or "
     "one that is not a number, a multipart body that does not parse. Fix the client's request; "
     "the detail names the part."},
    {"malformed-json", 400, "Request body is not valid JSON",
     "The body is not JSON (the detail gives the parser's position), is nested deeper than the "
     "limit, or repeats a key within one object. Send one well-formed JSON object."},
    {"invalid-request", 400, "Request does not match the API schema",
     "The JSON does not have the documented shape: an unknown field (the detail suggests the "
     "nearest known one), a wrong type, a missing field, a string not among the allowed values, "
     "an array of the wrong length, an unknown multipart part or query parameter. \"pointer\" "
     "names the first offending field and \"errors\" lists every one; /openapi.json has the "
     "schema."},
    {"unauthorized", 401, "Missing or wrong bearer token",
     "graspd runs with --api-token and the request under /v1 sent no \"Authorization: Bearer "
     "<token>\" header, or another token. Send the token graspd was started with."},
    {"not-found", 404, "Not found",
     "No endpoint at this path (GET / lists them), no cached result under this contour hash "
     "(plan it again with POST /v1/grasps), or no such file or problem page."},
    {"method-not-allowed", 405, "Method not allowed",
     "The path exists but does not take this method; the Allow header lists the ones it takes."},
    {"length-required", 411, "Content-Length required",
     "A POST came without a Content-Length header, or with Transfer-Encoding (chunked). Send the "
     "body with its Content-Length."},
    {"payload-too-large", 413, "Request body is too large",
     "The body is over --max-body-bytes. Send a smaller image or polygon."},
    {"image-too-large", 413, "Image is too large",
     "The image's width x height (read from its header, before decoding) is over the pixel "
     "limit (--max-image-pixels, or a lower image.max_pixels). Send a smaller image."},
    {"unsupported-media-type", 415, "Unsupported media type",
     "The Content-Type is not one the endpoint takes, the body has a Content-Encoding, or the "
     "image bytes are not a format graspd decodes (PNG, JPEG, BMP, TIFF, PNM) or contradict the "
     "declared image type. The detail lists what is accepted."},
    {"invalid-argument", 422, "Request value is out of range or inconsistent",
     "The request has the documented shape but a value cannot be planned: out of its range, "
     "inconsistent with another (from_deg > to_deg), too many vertices, a pose outside the joint "
     "limits. \"pointer\" names the field; the detail gives the allowed range."},
    {"degenerate-object", 422, "Object contour is degenerate",
     "The object has fewer than 3 distinct vertices, zero area, or crosses itself. Send a simple "
     "polygon."},
    {"object-too-large", 422, "Object is too large for the hand",
     "The hand cannot wrap the object. Scale the object down (check \"units\") or give a larger "
     "hand."},
    {"object-too-small", 422, "Object is too small to plan",
     "The object is below what the hand and the raster resolve. Scale it up (check \"units\") "
     "or plan at a finer resolution."},
    {"invalid-image", 422, "Image data is invalid",
     "The image is empty, truncated or corrupt, its header contradicts itself or the decoded "
     "image, or it has a zero dimension. Send the whole file."},
    {"no-object", 422, "No object found in the image",
     "Nothing but background is left once specks are removed: a blank image, or a threshold or "
     "polarity that keeps nothing. Give image.threshold or image.polarity, or a lower "
     "image.min_speck_px."},
    {"too-many-requests", 429, "Too many sweeps from this client",
     "This client already has as many sweeps queued or running as one client may. Retry after "
     "the Retry-After seconds, or wait for the answers it is waiting for."},
    {"too-many-connections", 429, "Too many connections from this client",
     "This client address already has as many connections open as one address may "
     "(--client-connections). Reuse the open ones (HTTP keep-alive) instead of opening more; this "
     "connection is closed."},
    {"internal-error", 500, "Internal error",
     "A bug or resource exhaustion, never the caller's fault. The detail names the request id "
     "under which graspd logged the cause; retry, and report the id if it persists."},
    {"cancelled", 503, "Planning was cancelled",
     "The request's deadline (deadline_ms, at most --max-deadline-ms) passed, or graspd stopped "
     "the sweep while shutting down. Retry with a longer deadline or a coarser search."},
    {"overloaded", 503, "Too many sweeps queued",
     "Every sweep slot (--queue-depth) is taken, so a request that needs a new sweep is refused "
     "at once. Retry after the Retry-After seconds; cached results are still answered."},
    {"shutting-down", 503, "graspd is shutting down",
     "graspd is draining and takes no new sweeps. Retry on another replica or after it restarts."},
    {"not-ready", 503, "Not ready",
     "GET /readyz: graspd has not finished its warm-up plan, is draining, or is overloaded. The "
     "detail says which; a load balancer should send requests elsewhere meanwhile."},
};
// clang-format on

/// A member that is a string, else "".
std::string string_member(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

/// The body's "status" when it is an HTTP status code (an integer 100..599), else 0.
int status_member(const nlohmann::json& j) {
  const auto it = j.find("status");
  if (it == j.end() || !it->is_number_integer()) return 0;
  const auto s = it->get<std::int64_t>();
  return s >= 100 && s <= 599 ? static_cast<int>(s) : 0;
}

}  // namespace

std::span<const ProblemType> problem_types() {
  return kProblemTypes;
}

const ProblemType* find_problem_type(std::string_view slug) {
  for (const ProblemType& t : kProblemTypes) {
    if (t.slug == slug) return &t;
  }
  return nullptr;
}

Problem make_problem(int status, std::string_view slug, std::string detail, std::string pointer) {
  Problem p;
  p.status = status;
  p.type = std::string(kProblemTypeBase) + std::string(slug);
  const ProblemType* t = find_problem_type(slug);
  p.title = t != nullptr ? std::string(t->title) : "Error";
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
  Problem p = make_problem(http_status(error.code), problem_slug(error.code), error.message,
                           std::move(pointer));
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

Problem problem_from_json(const nlohmann::json& body, int http_status) {
  Problem p;
  if (!body.is_object()) {
    p.status = http_status != 0 ? http_status : 500;
    p.title = "HTTP " + std::to_string(p.status);
    p.detail = "the answer is not problem details (an RFC 9457 JSON object)";
    return p;
  }
  const int body_status = status_member(body);
  p.status = http_status != 0 ? http_status : (body_status != 0 ? body_status : 500);
  p.type = string_member(body, "type");
  p.title = string_member(body, "title");
  if (p.title.empty()) {
    const ProblemType* t = find_problem_type(problem_slug(p));
    if (t != nullptr) p.title = std::string(t->title);
  }
  p.detail = string_member(body, "detail");
  p.pointer = string_member(body, "pointer");
  if (const auto errs = body.find("errors"); errs != body.end() && errs->is_array()) {
    for (const nlohmann::json& f : *errs) {
      if (f.is_object())
        p.errors.push_back({string_member(f, "pointer"), string_member(f, "detail"), p.status});
    }
  }
  return p;
}

}  // namespace grasp::api
