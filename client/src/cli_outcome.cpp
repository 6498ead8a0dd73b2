// One request of graspctl, run here (--local) or on graspd: its outcome and exit code.
#include "cli_outcome.h"

#include <chrono>
#include <cstdlib>
#include <ostream>
#include <sstream>

#include "cli_io.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"
#include "grasp/client/executor.h"
#include "grasp/vision/image.h"

namespace grasp::client::cli {
namespace {

using nlohmann::json;

int exit_code_of(int status) {
  if (status == 0) return kExitUnavailable;
  return status >= 500 ? kExitPlanningFailed : kExitInvalidRequest;
}

Outcome io_failure(const std::ostringstream& why) {
  Outcome out;
  out.status = 0;
  out.code = kExitIo;
  out.message = why.str();
  while (!out.message.empty() && out.message.back() == '\n') out.message.pop_back();
  return out;
}

/// From api's media type table; an unknown extension is sent as application/octet-stream and
/// graspd (or --local) tells the format from the bytes.
std::string media_type_of(const std::string& path) {
  return std::string(api::image_media_type_for_path(path));
}

}  // namespace

Outcome from_problem(const api::Problem& p) {
  return {false, api::to_json(p), p.status, exit_code_of(p.status), {}, {}};
}

Outcome from_client(ClientResult<json> r) {
  if (r) return {true, std::move(r).value(), 200, kExitOk, {}, {}};
  const ClientError& e = r.error();
  if (e.status() == 0)
    return {false, json::object(), 0, kExitUnavailable, "graspctl: " + e.message(), {}};
  json body = api::to_json(e.problem);
  if (!e.request_id.empty()) body["request_id"] = e.request_id;
  return {false, std::move(body), e.status(), exit_code_of(e.status()), {}, {}};
}

ClientOptions client_options(const Options& o) {
  ClientOptions c;
  c.base_url = o.server;
  while (!c.base_url.empty() && c.base_url.back() == '/') c.base_url.pop_back();
  if (const char* token = std::getenv("GRASPD_API_TOKEN"); token != nullptr) c.api_token = token;
  if (o.timeout_ms > 0) c.timeout = std::chrono::milliseconds(o.timeout_ms);
  if (o.retries > 0) c.retry.max_attempts = o.retries;
  return c;
}

Outcome run_one(const Options& o, const std::string& image_path, const std::string& request_path,
                std::istream& in) {
  std::ostringstream why;
  std::string text;
  if (!request_path.empty()) {
    auto read = read_input(request_path, in, why);
    if (!read) return io_failure(why);
    text = std::move(*read);
  }
  const Executor exec = thread_executor(o.threads ? o.threads : default_threads());
  const bool evaluate = o.command == "evaluate";
  Outcome out;
  if (o.command == "quality") {
    if (o.local) {
      auto r = api::run_quality_text(text);
      out = r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}} : from_problem(r.error());
    } else if (auto parsed = api::parse_json_text(text); !parsed) {
      out = from_problem(parsed.error());
    } else {
      out = from_client(Client(client_options(o)).quality(*parsed));
    }
    out.request = std::move(text);
    return out;
  }
  if (image_path.empty()) {
    if (o.local) {
      auto r = evaluate ? api::run_evaluate_text(text) : api::run_plan_text(text, exec);
      out = r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}} : from_problem(r.error());
    } else {
      auto parsed = api::parse_json_text(text);
      if (!parsed) {
        out = from_problem(parsed.error());
      } else {
        const Client client(client_options(o));
        out = from_client(evaluate ? client.evaluate(*parsed) : [&]() -> ClientResult<json> {
          auto r = client.plan(*parsed);
          if (!r) return r.error();
          return r->json;
        }());
      }
    }
    out.request = std::move(text);
    return out;
  }
  json options = json::object();
  if (!text.empty()) {
    auto parsed = api::parse_json_text(text);
    if (!parsed) return from_problem(parsed.error());
    options = *parsed;
  }
  if (options.is_object()) options["image"] = o.image_options;
  const auto bytes = read_input(image_path, in, why);
  if (!bytes) return io_failure(why);
  if (o.local) {
    auto r = vision::plan_image(*bytes, "", options, exec);
    return r ? Outcome{true, std::move(r).value(), 200, kExitOk, {}, {}} : from_problem(r.error());
  }
  ImageRequest image;
  image.bytes = *bytes;
  image.content_type = media_type_of(image_path);
  image.options = options;
  image.multipart = true;
  auto r = Client(client_options(o)).plan_image(image);
  if (!r) return from_client(r.error());
  return from_client(r->json);
}

int report(const Outcome& r, std::ostream& err) {
  if (!r.message.empty()) {
    err << r.message << "\n";
  } else {
    err << r.body.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  }
  return r.code;
}

int report_problem(const api::Problem& p, std::ostream& err) {
  err << api::to_json(p).dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  return p.status >= 500 ? kExitPlanningFailed : kExitInvalidRequest;
}

}  // namespace grasp::client::cli
