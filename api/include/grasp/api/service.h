#pragma once
/// One-call operations shared by graspctl --local and the graspd HTTP service: request JSON in,
/// response JSON or a Problem out. No I/O, no threads of their own (the Executor is injected).
///
// clang-format off
///   run_plan       REQUEST  -> RESULT
///   run_evaluate   EVALUATE -> {"contour_hash", "object", "grasps": [GRASP...], "params",
///                              "timing_ms"}
///   run_quality    QUALITY  -> the closure metrics of explicit contacts (POST /v1/quality)
///   defaults_json           -> every default constant and limit (GET /v1/hand, graspctl hand)
// clang-format on
///
/// The object is planned as its canonical contour (response.h), centred at its area centroid,
/// and the answer is translated back into the caller's frame: equal contour_hash values give
/// equal results up to that translation. A valid request always gets a RESULT, even when no grasp
/// is feasible (best.feasible is then false); problems are only for requests that cannot be
/// planned.

#include <chrono>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "grasp/api/problem.h"
#include "grasp/api/request.h"
#include "grasp/api/response.h"
#include "grasp/core/search.h"

namespace grasp::api {

ApiResult<nlohmann::json> run_plan(const nlohmann::json& request, const Executor& exec,
                                   const StopPredicate& stop = {},
                                   const RequestLimits& limits = {});
/// Poses are independent: exec spreads them (each index exactly once; the answer does not
/// depend on the executor). stop is asked before each pose: once it answers true, the poses not
/// yet started are not scored, their indices go to *not_scored (ascending) and the answer is a
/// 503 "cancelled" problem.
ApiResult<nlohmann::json> run_evaluate(const nlohmann::json& request,
                                       const RequestLimits& limits = {},
                                       const Executor& exec = serial_executor(),
                                       const StopPredicate& stop = {},
                                       std::vector<std::size_t>* not_scored = nullptr);
/// run_evaluate of a request already parsed (parse_evaluate_request, or an image's outline with
/// its fields: evaluate_input in plan_input.h): the same answer, no JSON read again.
ApiResult<nlohmann::json> evaluate_parsed(const EvaluateRequest& request,
                                          const Executor& exec = serial_executor(),
                                          const StopPredicate& stop = {},
                                          std::vector<std::size_t>* not_scored = nullptr);

/// The same from JSON text (timing_ms.total then includes parsing).
ApiResult<nlohmann::json> run_plan_text(std::string_view body, const Executor& exec,
                                        const StopPredicate& stop = {},
                                        const RequestLimits& limits = {});
ApiResult<nlohmann::json> run_evaluate_text(std::string_view body,
                                            const RequestLimits& limits = {});

/// POST /v1/quality: {"contacts": [{"point": [x, y], "normal": [nx, ny]}, ...] (at least 2),
/// "mu" (default 0.5), "reference" (default [0, 0]), "torque_scale" (default 1)} -> the
/// closure_json metrics (contacts with link -1, normals normalised). 400 for wrong shapes/types,
/// 422 (with a pointer) for fewer than 2 contacts, a zero normal, mu < 0 or torque_scale <= 0.
ApiResult<nlohmann::json> run_quality(const nlohmann::json& request);
ApiResult<nlohmann::json> run_quality_text(std::string_view body, const RequestLimits& limits = {});

/// run_plan in two steps, for a results cache: prepare_plan validates the REQUEST and finds its
/// canonical contour and hash (the cache key) without planning; plan_prepared plans it and
/// answers in the canonical frame (translate_result(..., canonical.offset) moves the answer into
/// the caller's frame). run_plan == translate_result(plan_prepared(prepare_plan(r)), offset).
struct PreparedPlan {
  PlanParams params;           ///< validated
  CanonicalContour canonical;  ///< what is planned
  std::string contour_hash;    ///< canonical_hash(canonical.contour, params, closure_mu, obstacles)
  double closure_mu = kDefaultClosureMu;
  std::vector<Polygon> obstacles;  ///< canonical_obstacles: those near the part, canonical frame
  /// "cache": {"similar"}: a results cache may answer from a similar part (api/similar.h).
  /// Not part of contour_hash: it changes where an answer may come from, not a full plan.
  bool similar = true;
  /// "frame": answered with each grasp's "pose_base" too (frame.h); not part of contour_hash.
  std::optional<WorkFrame> frame;
};
ApiResult<PreparedPlan> prepare_plan(const nlohmann::json& request,
                                     const RequestLimits& limits = {});
/// The same for a request already parsed (parse_plan_request, or an image's outline with its
/// fields: plan_input.h): canonical contour, obstacles near it, hash.
ApiResult<PreparedPlan> prepare_plan(const PlanRequest& request);
/// RESULT in the canonical frame; timing_ms.total covers this call only.
ApiResult<nlohmann::json> plan_prepared(const PreparedPlan& plan, const Executor& exec,
                                        const StopPredicate& stop = {});

/// params_json of the defaults plus "limits" and "algorithm_version".
nlohmann::json defaults_json(const RequestLimits& limits = {});

}  // namespace grasp::api
