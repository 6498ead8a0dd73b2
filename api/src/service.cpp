#include "grasp/api/service.h"

#include <exception>

#include "grasp/api/response.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

constexpr const char* kPolygonPointer = "/object/polygon";

/// Canonical contour and planner, or the problem with them.
ApiResult<Planner> make_planner(const Polygon& polygon, const PlanParams& params, Polygon& canonical) {
  auto c = canonical_contour(polygon);
  if (!c) return problem_from_error(c.error(), kPolygonPointer);
  canonical = std::move(c).value();
  auto planner = Planner::create(canonical, params);
  if (!planner) return problem_from_error(planner.error(), kPolygonPointer);
  return std::move(planner).value();
}

ApiResult<json> plan_impl(const json& request, const Executor& exec, const StopPredicate& stop,
                          const RequestLimits& limits, Clock::time_point t0) {
  auto req = parse_plan_request(request, limits);
  if (!req) return req.problem();
  Polygon canonical;
  auto planner = make_planner(req->polygon, req->params, canonical);
  if (!planner) return planner.problem();
  const auto sweep_start = Clock::now();
  auto result = planner->search(exec, stop);
  const double sweep_ms = ms_since(sweep_start);
  if (!result) return problem_from_error(result.error());
  json out = result_json(*planner, *result, contour_hash(canonical, req->params), {});
  out["timing_ms"] = timing_json({ms_since(t0), sweep_ms});
  return out;
}

ApiResult<json> evaluate_impl(const json& request, const RequestLimits& limits, Clock::time_point t0) {
  auto req = parse_evaluate_request(request, limits);
  if (!req) return req.problem();
  Polygon canonical;
  auto planner = make_planner(req->polygon, req->params, canonical);
  if (!planner) return planner.problem();
  const auto sweep_start = Clock::now();
  json grasps = json::array();
  for (const HandPose& pose : req->poses) {
    Grasp g = planner->evaluate(pose);
    g.pose = pose;  // exactly as sent (the core's frame round trip may move it by an ulp)
    grasps.push_back(grasp_json(g, *planner));
  }
  const double sweep_ms = ms_since(sweep_start);
  return json{{"contour_hash", contour_hash(canonical, req->params)},
              {"algorithm_version", kAlgorithmVersion},
              {"object", object_json(planner->object())},
              {"grasps", std::move(grasps)},
              {"params", params_json(req->params)},
              {"timing_ms", timing_json({ms_since(t0), sweep_ms})}};
}

/// Runs f, turning an escaped exception (a bug or exhaustion) into a 500 problem.
template <typename F>
ApiResult<json> guarded(F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    return make_problem(500, "internal-error", std::string("internal error: ") + e.what());
  }
}

}  // namespace

ApiResult<json> run_plan(const json& request, const Executor& exec, const StopPredicate& stop,
                         const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&] { return plan_impl(request, exec, stop, limits, t0); });
}

ApiResult<json> run_evaluate(const json& request, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&] { return evaluate_impl(request, limits, t0); });
}

ApiResult<json> run_plan_text(std::string_view body, const Executor& exec, const StopPredicate& stop,
                              const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&]() -> ApiResult<json> {
    auto request = parse_json_text(body, limits);
    if (!request) return request.problem();
    return plan_impl(*request, exec, stop, limits, t0);
  });
}

ApiResult<json> run_evaluate_text(std::string_view body, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&]() -> ApiResult<json> {
    auto request = parse_json_text(body, limits);
    if (!request) return request.problem();
    return evaluate_impl(*request, limits, t0);
  });
}

json defaults_json(const RequestLimits& limits) {
  const PlanParams defaults;
  json out = params_json(defaults);
  out["algorithm_version"] = kAlgorithmVersion;
  out["units"] = json::array({"mm", "cm", "m", "in"});
  out["limits"] = {{"max_vertices", limits.max_vertices},
                   {"max_poses", limits.max_poses},
                   {"max_depth", limits.max_depth},
                   {"max_angles", defaults.search.max_angles},
                   {"max_alternatives", defaults.search.max_alternatives}};
  return out;
}

}  // namespace grasp::api
