#include "grasp/api/service.h"

#include <array>
#include <cmath>
#include <exception>
#include <vector>

#include "grasp/api/elapsed.h"
#include "grasp/api/json_reader.h"
#include "grasp/api/response.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr const char* kPolygonPointer = "/object/polygon";

ApiResult<CanonicalContour> canonical_for(const Polygon& polygon) {
  auto c = canonicalize(polygon);
  if (!c) return problem_from_error(c.error(), kPolygonPointer);
  return std::move(c).value();
}

ApiResult<Planner> make_planner(const Polygon& canonical, const PlanParams& params,
                                const std::vector<Polygon>& obstacles = {}) {
  auto planner = Planner::create(canonical, params, obstacles);
  if (!planner) return problem_from_error(planner.error(), kPolygonPointer);
  return std::move(planner).value();
}

ApiResult<PreparedPlan> prepare_typed(const PlanRequest& req) {
  auto canonical = canonical_for(req.polygon);
  if (!canonical) return canonical.error();
  PreparedPlan plan{req.params, std::move(canonical).value(), {}, req.closure_mu, {}, req.similar,
                    req.frame};
  plan.obstacles = canonical_obstacles(req.obstacles, plan.canonical, plan.params);
  plan.contour_hash =
      canonical_hash(plan.canonical.contour, plan.params, plan.closure_mu, plan.obstacles);
  return plan;
}

ApiResult<PreparedPlan> prepare_impl(const json& request, const RequestLimits& limits) {
  auto req = parse_plan_request(request, limits);
  if (!req) return req.error();
  return prepare_typed(*req);
}

ApiResult<json> plan_prepared_impl(const PreparedPlan& plan, const Executor& exec,
                                   const StopPredicate& stop, Clock::time_point t0) {
  auto planner = make_planner(plan.canonical.contour, plan.params, plan.obstacles);
  if (!planner) return planner.error();
  const auto sweep_start = Clock::now();
  auto result = planner->search(exec, stop);
  const double sweep_ms = ms_since(sweep_start);
  if (!result) return problem_from_error(result.error());
  const ClosureFrame closure = closure_frame(plan.canonical.contour, plan.closure_mu);
  json out = result_json(*planner, *result, plan.contour_hash, {}, &closure);
  out["timing_ms"] = timing_json({ms_since(t0), sweep_ms});
  return out;
}

ApiResult<json> plan_impl(const json& request, const Executor& exec, const StopPredicate& stop,
                          const RequestLimits& limits, Clock::time_point t0) {
  auto plan = prepare_impl(request, limits);
  if (!plan) return plan.error();
  auto out = plan_prepared_impl(*plan, exec, stop, t0);
  if (!out) return out;
  json moved = translate_result(*out, plan->canonical.offset);
  moved["timing_ms"] = timing_json({ms_since(t0), (*out)["timing_ms"]["sweep"].get<double>()});
  return moved;
}

ApiResult<json> evaluate_parsed_impl(const EvaluateRequest& req, const Executor& exec,
                                     Clock::time_point t0, const StopPredicate& stop,
                                     std::vector<std::size_t>* not_scored) {
  auto canonical = canonical_for(req.polygon);
  if (!canonical) return canonical.error();
  const Vec2 offset = canonical->offset;
  if (stop && stop()) {  // before the raster is made: nothing scored
    if (not_scored) {
      not_scored->resize(req.poses.size());
      for (std::size_t k = 0; k < not_scored->size(); ++k) (*not_scored)[k] = k;
    }
    return make_problem(503, "cancelled", "no pose was scored: the evaluation was stopped");
  }
  std::vector<Polygon> obstacles = req.obstacles;
  for (Polygon& o : obstacles) {
    for (Vec2& v : o) v = v - offset;
  }
  auto planner = make_planner(canonical->contour, req.params, obstacles);
  if (!planner) return planner.error();
  const ClosureFrame closure = closure_frame(canonical->contour, req.closure_mu);
  const auto sweep_start = Clock::now();
  std::vector<json> each(req.poses.size());
  std::vector<char> skipped(each.size(), 0);  // written by one index each
  exec(each.size(), [&](std::size_t k) {
    if (stop && stop()) {
      skipped[k] = 1;
      return;
    }
    HandPose pose = req.poses[k];
    pose.palm = pose.palm - offset;  // into the canonical frame
    Grasp g = planner->evaluate(pose);
    g.pose = pose;
    each[k] = grasp_json(g, *planner, &closure);
  });
  const double sweep_ms = ms_since(sweep_start);
  std::vector<std::size_t> left;
  for (std::size_t k = 0; k < skipped.size(); ++k) {
    if (skipped[k]) left.push_back(k);
  }
  if (!left.empty()) {
    const std::string detail = std::to_string(left.size()) + " of " +
                               std::to_string(skipped.size()) +
                               " poses were not scored: the evaluation was stopped";
    if (not_scored) *not_scored = std::move(left);
    return make_problem(503, "cancelled", detail);
  }
  json out = translate_result(
      json{{"contour_hash",
            canonical_hash(canonical->contour, req.params, req.closure_mu,
                           canonical_obstacles(req.obstacles, *canonical, req.params))},
           {"algorithm_version", kAlgorithmVersion},
           {"object", object_json(planner->object())},
           {"grasps", std::move(each)},
           {"params", params_json(req.params)}},
      offset);
  for (std::size_t k = 0; k < req.poses.size(); ++k) {
    // Exactly as sent (the round trip through the canonical frame may move it by an ulp).
    out["grasps"][k]["palm"]["x"] = req.poses[k].palm.x;
    out["grasps"][k]["palm"]["y"] = req.poses[k].palm.y;
  }
  out["timing_ms"] = timing_json({ms_since(t0), sweep_ms});
  return out;
}

ApiResult<json> evaluate_impl(const json& request, const RequestLimits& limits,
                              const Executor& exec, Clock::time_point t0,
                              const StopPredicate& stop = {},
                              std::vector<std::size_t>* not_scored = nullptr) {
  auto req = parse_evaluate_request(request, limits);
  if (!req) return req.error();
  return evaluate_parsed_impl(*req, exec, t0, stop, not_scored);
}

ApiResult<json> quality_impl(const json& request) {
  detail::Errors errors;
  const detail::ObjectReader root(&request, "", errors,
                                  {"contacts", "mu", "reference", "torque_scale"});
  if (!root.present()) return errors.problem();
  std::vector<WrenchContact> contacts;
  if (const json* list = root.require("contacts"); list != nullptr) {
    const std::string ptr = root.pointer("contacts");
    if (!list->is_array()) {
      errors.shape(ptr, ptr + " must be an array of {\"point\", \"normal\"}, got " +
                            detail::type_name(*list));
    } else if (list->size() < 2) {
      errors.value(ptr,
                   ptr + " must hold at least 2 contacts, got " + std::to_string(list->size()));
    } else {
      for (std::size_t k = 0; k < list->size(); ++k) {
        const std::string cp = detail::pointer_join(ptr, k);
        const detail::ObjectReader c(&(*list)[k], cp, errors, {"point", "normal"});
        if (!c.present()) continue;
        c.require("point");
        c.require("normal");
        std::array<double, 2> point{}, normal{};
        const bool have_point = c.numbers("point", point, "[x, y]");
        const bool have_normal = c.numbers("normal", normal, "[nx, ny]");
        if (have_normal && !(std::hypot(normal[0], normal[1]) > 1e-12)) {
          errors.value(c.pointer("normal"),
                       c.pointer("normal") + " must be a non-zero vector (the inward normal)");
        }
        if (have_point && have_normal)
          contacts.push_back({{point[0], point[1]}, {normal[0], normal[1]}, -1});
      }
    }
  }
  double mu = kDefaultClosureMu, torque_scale = 1.0;
  std::array<double, 2> reference{0.0, 0.0};
  if (root.number("mu", mu) && !(mu >= 0.0)) {
    errors.value(root.pointer("mu"), root.pointer("mu") + " must be >= 0");
  }
  if (root.number("torque_scale", torque_scale) && !(torque_scale > 0.0)) {
    errors.value(root.pointer("torque_scale"), root.pointer("torque_scale") + " must be > 0");
  }
  root.numbers("reference", reference, "[x, y]");
  if (!errors.empty()) return errors.problem();
  auto m = closure_metrics(contacts, {reference[0], reference[1]}, torque_scale, mu);
  if (!m) return problem_from_error(m.error(), "/contacts");
  return closure_json(*m);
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

ApiResult<json> run_evaluate(const json& request, const RequestLimits& limits, const Executor& exec,
                             const StopPredicate& stop, std::vector<std::size_t>* not_scored) {
  const auto t0 = Clock::now();
  return guarded([&] { return evaluate_impl(request, limits, exec, t0, stop, not_scored); });
}

ApiResult<json> evaluate_parsed(const EvaluateRequest& request, const Executor& exec,
                                const StopPredicate& stop, std::vector<std::size_t>* not_scored) {
  const auto t0 = Clock::now();
  return guarded([&] { return evaluate_parsed_impl(request, exec, t0, stop, not_scored); });
}

ApiResult<PreparedPlan> prepare_plan(const json& request, const RequestLimits& limits) {
  try {
    return prepare_impl(request, limits);
  } catch (const std::exception& e) {
    return make_problem(500, "internal-error", std::string("internal error: ") + e.what());
  }
}

ApiResult<PreparedPlan> prepare_plan(const PlanRequest& request) {
  try {
    return prepare_typed(request);
  } catch (const std::exception& e) {
    return make_problem(500, "internal-error", std::string("internal error: ") + e.what());
  }
}

ApiResult<json> plan_prepared(const PreparedPlan& plan, const Executor& exec,
                              const StopPredicate& stop) {
  const auto t0 = Clock::now();
  return guarded([&] { return plan_prepared_impl(plan, exec, stop, t0); });
}

ApiResult<json> run_plan_text(std::string_view body, const Executor& exec,
                              const StopPredicate& stop, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&]() -> ApiResult<json> {
    auto request = parse_json_text(body, limits);
    if (!request) return request.error();
    return plan_impl(*request, exec, stop, limits, t0);
  });
}

ApiResult<json> run_evaluate_text(std::string_view body, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  return guarded([&]() -> ApiResult<json> {
    auto request = parse_json_text(body, limits);
    if (!request) return request.error();
    return evaluate_impl(*request, limits, serial_executor(), t0);
  });
}

ApiResult<json> run_quality(const json& request) {
  return guarded([&] { return quality_impl(request); });
}

ApiResult<json> run_quality_text(std::string_view body, const RequestLimits& limits) {
  return guarded([&]() -> ApiResult<json> {
    auto request = parse_json_text(body, limits);
    if (!request) return request.error();
    return quality_impl(*request);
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
