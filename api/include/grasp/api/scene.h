#pragma once
/// A scene: the parts of one picture planned together (docs/method.md, "Obstacles"; docs/api.md,
/// "Scenes"). Shared by graspd (each part through its results cache) and vision::plan_image
/// (graspctl --local): the order of the parts, what a deadline leaves out, and the warnings.
///
/// Orders:
///   "q"         every part planned with all the others as obstacles, then sorted by best Q
///               (sort_by_best_q): the pick order of parts that all stay where they lie.
///   "clearing"  greedy: the best graspable part (feasible best grasp, Q > 0) with all the others
///               in place is picked first; each next part is the best graspable one planned with
///               only the parts not yet picked as obstacles. After a pick only the parts the
///               picked one was near (grasp::obstacles_near of the part's outline) are prepared
///               again, and re-planned only when their contour_hash changed. Parts with no grasp
///               left at any step come last, unpicked, named in a warning.
///
/// A deadline (the stop predicate the part planner honours) answers what was planned in time:
/// the parts whose plan was cancelled are named in one warning; only when no part was planned is
/// the answer the first cancellation's problem.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "grasp/api/plan_input.h"
#include "grasp/api/problem.h"
#include "grasp/api/service.h"
#include "grasp/core/search.h"

namespace grasp::api {

/// "q", "clearing".
const char* scene_order_name(SceneOrder order);

/// The pick order of the "q" order: feasible best grasps first, then higher best Q, then the
/// order given (stable). results: RESULTs.
void sort_by_best_q(std::vector<nlohmann::json>& results);

/// Plans one prepared part on one worker (serially): its answer in the image's frame
/// (plan_answer of the part's image), or a problem (>= 500: cancelled, e.g. by the deadline).
/// part: the part's index in the scene (by area, largest 0). Called concurrently.
using ScenePartPlanner =
    std::function<ApiResult<nlohmann::json>(std::size_t part, const PreparedPlan& plan)>;

/// A scene's answer before the caller's own fields ("timing_ms", "request_id").
struct SceneAnswer {
  /// Answer order. "q": as sort_by_best_q. "clearing": the picked parts in pick order, each with
  /// "pick" (its index in objects), "part" (by area, largest 0) and "assumed_gone" (the "pick"
  /// indices of the parts picked before it that lay near it: its plan holds once they are gone),
  /// then the unpicked parts (no "pick"), best first.
  std::vector<nlohmann::json> objects;
  nlohmann::json warnings = nlohmann::json::array();
};

/// A scene ready to plan: every part prepared with all the others in place.
struct PreparedScene {
  const std::vector<ScenePart>* parts = nullptr;   ///< not owned; must outlive planning
  std::vector<std::optional<PreparedPlan>> plans;  ///< per part; nullopt: cannot be planned
  /// Per part, the other parts near enough to reach its hand (grasp::obstacles_near), ascending.
  std::vector<std::vector<std::size_t>> near;
  std::size_t obstacles_sent = 0;  ///< obstacles the request sent itself, before the parts
  nlohmann::json warnings = nlohmann::json::array();  ///< the parts that cannot be planned
};

/// Prepares a scene (plan_input's ScenePart list, largest first: each part's request holds the
/// obstacles the request sent, then every other part in index order) without planning. A part
/// whose request or preparation fails is a warning (it stays an obstacle for the others), unless
/// the failure is a 400 (the scene's own fields) or the part is the largest: then that problem.
ApiResult<PreparedScene> prepare_scene(const std::vector<ScenePart>& parts);

/// Plans a prepared scene in `order`. exec runs the parts of each step in parallel (each index
/// once); plan plans one part. 503 (the first cancellation) only when no part was planned; a
/// part's plan failing with another 5xx (a fault, not the part) is the scene's answer.
ApiResult<SceneAnswer> plan_scene(const PreparedScene& scene, SceneOrder order,
                                  const Executor& exec, const ScenePartPlanner& plan);

}  // namespace grasp::api
