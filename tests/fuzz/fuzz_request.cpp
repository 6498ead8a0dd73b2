// Fuzz target: request JSON text -> parse_json_text -> the validation of every request kind
// (plan: prepare_plan, which validates and canonicalises without planning; evaluate; quality;
// image options). No sweep runs. Findings: sanitizer reports, escaped exceptions, 5xx problems,
// answers that cannot be serialised, and a cache key that changes when the request is re-sent.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "grasp/api/request.h"
#include "grasp/api/service.h"
#include "grasp/vision/image.h"

namespace {

using grasp::fuzz::checked;
using grasp::fuzz::fail;
using grasp::fuzz::guarded;
using nlohmann::json;

grasp::api::RequestLimits limits() {
  grasp::api::RequestLimits l;
  l.max_vertices = 2000;  // keeps one input's work small; the rules are the same at any limit
  l.max_poses = 50;
  return l;
}

void check_plan(const json& request) {
  const auto plan = grasp::api::prepare_plan(request, limits());
  const grasp::api::PreparedPlan* p = checked(plan, "prepare_plan");
  if (p == nullptr) return;
  if (p->contour_hash.rfind("sha256:", 0) != 0) fail("contour_hash " + p->contour_hash);
  // The same request sent again as text must give the same cache key.
  const auto again = grasp::api::parse_json_text(grasp::fuzz::dumped(request, "request"), limits());
  if (!again) fail("a valid request does not parse after dump(): " + again.error().detail);
  const auto plan2 = grasp::api::prepare_plan(*again, limits());
  if (!plan2 || plan2->contour_hash != p->contour_hash) fail("contour_hash differs on re-send");
}

void check_image_options(const json& request) {
  if (!request.is_object()) return;
  const auto it = request.find("image");
  if (it == request.end()) return;
  checked(grasp::vision::image_options_from_json(*it), "image_options_from_json");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  guarded("request validation", [&] {
    const auto parsed = grasp::api::parse_json_text(text, limits());
    const json* request = checked(parsed, "parse_json_text");
    if (request == nullptr) return;
    check_plan(*request);
    checked(grasp::api::parse_evaluate_request(*request, limits()), "parse_evaluate_request");
    // Quality runs qhull on at most a few contacts' wrenches: cheap, and part of validation.
    if (const auto q = grasp::api::run_quality(*request); q.ok()) {
      grasp::fuzz::dumped(*q, "quality answer");
    } else {
      grasp::fuzz::check_problem(q.error(), "run_quality");
    }
    check_image_options(*request);
  });
  return 0;
}
