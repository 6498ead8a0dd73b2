#pragma once
/// One-call operations shared by graspctl --local and the graspd HTTP service: request JSON in,
/// response JSON or a Problem out. No I/O, no threads of their own (the Executor is injected).
///
///   run_plan      REQUEST  -> RESULT
///   run_evaluate  EVALUATE -> {"contour_hash", "object", "grasps": [GRASP...], "params", "timing_ms"}
///   defaults_json          -> every default constant and limit (GET /v1/hand, graspctl hand)
///
/// The object is planned as its canonical contour (response.h), so equal contour_hash values
/// give equal results. A valid request always gets a RESULT, even when no grasp is feasible
/// (best.feasible is then false); problems are only for requests that cannot be planned.

#include <chrono>
#include <string_view>

#include <nlohmann/json.hpp>

#include "grasp/api/problem.h"
#include "grasp/api/request.h"
#include "grasp/core/search.h"

namespace grasp::api {

ApiResult<nlohmann::json> run_plan(const nlohmann::json& request, const Executor& exec,
                                   const StopPredicate& stop = {}, const RequestLimits& limits = {});
ApiResult<nlohmann::json> run_evaluate(const nlohmann::json& request, const RequestLimits& limits = {});

/// The same from JSON text (timing_ms.total then includes parsing).
ApiResult<nlohmann::json> run_plan_text(std::string_view body, const Executor& exec,
                                        const StopPredicate& stop = {},
                                        const RequestLimits& limits = {});
ApiResult<nlohmann::json> run_evaluate_text(std::string_view body, const RequestLimits& limits = {});

/// params_json of the defaults plus "limits" and "algorithm_version".
nlohmann::json defaults_json(const RequestLimits& limits = {});

}  // namespace grasp::api
