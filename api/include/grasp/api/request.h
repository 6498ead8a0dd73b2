#pragma once
/// Requests: JSON text -> nlohmann::json -> validated core inputs.
///
/// Field rules (docs in README / graspctl help):
///  * Unknown fields are rejected (400 invalid-request) with the field's JSON pointer, the allowed
///    names and a did-you-mean: a robot cell that sends "serch" for "search" learns it at once
///    instead of silently planning with defaults.
///  * "units" ("mm", "cm", "m", "in"; default "mm") scales the object polygon only. Every other
///    length -- hand, resolution_mm, evaluate poses -- and every length of every response is mm.
///  * A value that may be given in two places (resolution_mm and coverage top-level or in
///    "raster"; alternatives top-level or in "search") may be given in both only if equal, so the
///    "params" of a RESULT can be sent back as a request.
///  * Derived hand fields (max_object_extent_mm, min_object_extent_mm) and the fixed units of
///    "quality" (angle_unit "deg", contact_length_unit "mm") are accepted only with the values
///    they have, for the same reason.
///  * "obstacles" (plan and evaluate): polygons in the object's units and frame that no strip of
///    the hand may overlap (the other parts of a scene, fixtures); each a simple polygon (422
///    invalid-argument with /obstacles/k otherwise), at most max_obstacles of them and
///    max_obstacle_vertices vertices in all.
///  * Parsed requests are validated with the core's rules (422 with a pointer to the field).

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/frame.h"
#include "grasp/api/problem.h"
#include "grasp/core/search.h"

namespace grasp::api {

struct RequestLimits {
  std::size_t max_vertices = 100000;  ///< object polygon vertices
  std::size_t max_poses = 10000;      ///< poses of one evaluate request
  std::size_t max_obstacles = 64;     ///< obstacle polygons of one request (a scene's parts too)
  std::size_t max_obstacle_vertices = 100000;  ///< vertices of all obstacles together
  int max_depth = 64;                          ///< JSON nesting depth
};

struct PlanRequest {
  Polygon polygon;                 ///< mm, caller frame, as sent (not yet cleaned)
  std::vector<Polygon> obstacles;  ///< mm, caller frame, simple polygons as sent
  PlanParams params;               ///< validated
  double closure_mu = 0.5;  ///< "closure": {"mu"}: friction of the wrench-space metrics (>= 0)
  bool similar = true;      ///< "cache": {"similar"}: may be answered from a similar part
  /// "frame": the work plane in the robot's base frame (frame.h): each grasp then also gives
  /// "pose_base". Not part of the plan: the same plan, answered in one more frame.
  std::optional<WorkFrame> frame;
};

struct EvaluateRequest {
  Polygon polygon;                 ///< mm, caller frame, as sent
  std::vector<Polygon> obstacles;  ///< mm, caller frame, simple polygons as sent
  PlanParams params;               ///< validated (search part unused)
  double closure_mu = 0.5;         ///< "closure": {"mu"}
  std::vector<HandPose> poses;     ///< caller frame, mm and degrees, within the joint limits
};

/// Parses JSON text. 400 malformed-json with the parser's byte position for bad syntax, nesting
/// deeper than limits.max_depth, or a key repeated within one object.
ApiResult<nlohmann::json> parse_json_text(std::string_view text, const RequestLimits& limits = {});

/// REQUEST -> PlanRequest.
ApiResult<PlanRequest> parse_plan_request(const nlohmann::json& request,
                                          const RequestLimits& limits = {});
/// The REQUEST fields of an object found elsewhere (an image: fields without "object") and its
/// outline (mm) -> PlanRequest: what parse_plan_request makes of the fields with
/// {"object": {"polygon": outline_mm}} and extra_obstacles_mm appended to their "obstacles" (a
/// scene's other parts), the same checks in the same order, without building that JSON. The
/// outline and the extra obstacles are mm whatever "units" says (callers refuse other units).
ApiResult<PlanRequest> parse_plan_request(const nlohmann::json& fields, const Polygon& outline_mm,
                                          const std::vector<Polygon>& extra_obstacles_mm,
                                          const RequestLimits& limits = {});
/// EVALUATE -> EvaluateRequest.
ApiResult<EvaluateRequest> parse_evaluate_request(const nlohmann::json& request,
                                                  const RequestLimits& limits = {});
/// The EVALUATE fields of an image's object (fields without "object") and its outline (mm) ->
/// EvaluateRequest: as parse_plan_request's outline form, the same checks as the JSON path.
ApiResult<EvaluateRequest> parse_evaluate_request(const nlohmann::json& fields,
                                                  const Polygon& outline_mm,
                                                  const RequestLimits& limits = {});

/// Millimetres per unit: "mm" 1, "cm" 10, "m" 1000, "in" 25.4; 0 for anything else.
double millimetres_per(std::string_view units);

/// Refuses an obstacle that is not a simple polygon of non-zero area (422 invalid-argument at
/// pointer); nullopt when it is one.
std::optional<Problem> check_obstacle(const Polygon& obstacle, const std::string& pointer);

/// The core's validation of params as a Problem (422) whose pointer names the offending field
/// (its section when the rule spans fields); nullopt when valid.
std::optional<Problem> validate_params(const PlanParams& params);

}  // namespace grasp::api
