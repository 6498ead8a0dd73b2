#pragma once
/// Responses: core results -> JSON (the RESULT / GRASP contract), and the contour hash.
/// Every length is mm and every angle degrees (from +x toward +y of the caller frame).
/// Deterministic: the same inputs give the same bytes (timing_ms aside).

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/core/closure.h"
#include "grasp/core/search.h"

namespace grasp::api {

/// Version of the algorithm behind the answers; part of contour_hash. Raised whenever the answer
/// to the same request may change, so that no cache (in memory or shared through Redis) serves a
/// result an older algorithm planned.
inline constexpr std::string_view kAlgorithmVersion = "graspd-core/7";

/// Default Coulomb friction coefficient of the wrench-space metrics ("closure": {"mu": ...}).
inline constexpr double kDefaultClosureMu = 0.5;

/// Decimal places of canonical contour coordinates (mm): 1e-6 mm.
inline constexpr int kCanonicalDecimals = 6;

/// The contour graspd plans on, and where it sits in the caller's frame.
struct CanonicalContour {
  /// The cleaned polygon (clean_polygon) minus its area centroid, coordinates rounded to
  /// kCanonicalDecimals, counter-clockwise, starting at the lexicographically smallest (x, then
  /// y) vertex. The same outline in either orientation, from any start vertex and at any
  /// position gives the same canonical contour, hence the same hash and the same result.
  Polygon contour;
  /// caller frame = canonical frame + offset: the area centroid of the cleaned polygon (mm).
  Vec2 offset;
};
Result<CanonicalContour> canonicalize(const Polygon& mm_polygon);
/// canonicalize(mm_polygon).contour.
Result<Polygon> canonical_contour(const Polygon& mm_polygon);

/// "sha256:<64 hex>" of the canonical contour, params_json(params) and kAlgorithmVersion: equal
/// hashes mean equal results in the canonical frame (a cache key). A translated copy of an
/// outline has the same hash; its result is the same one translated by the offset.
std::string contour_hash(const Polygon& mm_polygon, const PlanParams& params);
/// The same hash for a contour that is already canonical (canonicalize is not idempotent to the
/// last rounding digit, so a canonical contour is hashed as it is).
/// A closure mu other than kDefaultClosureMu is part of the hash (the default leaves it as it was).
/// obstacles: the canonical obstacles near the part (canonical_obstacles); none leaves the hash as
/// it was, so a part with no obstacle near enough to touch the open hand is the same problem.
std::string canonical_hash(const Polygon& canonical, const PlanParams& params,
                           double closure_mu = kDefaultClosureMu,
                           const std::vector<Polygon>& obstacles = {});

/// The obstacles (mm, caller frame) that can touch the hand of a plan for the canonical contour
/// (grasp::obstacles_near), moved into its frame (minus offset), rounded, oriented and started
/// like a canonical contour, and sorted: the same neighbours in any order give the same list.
/// Obstacles clean_polygon refuses are left out (requests are validated before).
std::vector<Polygon> canonical_obstacles(const std::vector<Polygon>& obstacles_mm,
                                         const CanonicalContour& canonical,
                                         const PlanParams& params);

/// A RESULT (or an evaluate answer) moved from the canonical frame into the caller's: offset is
/// added to every position -- object centroid and bbox, obstacles; palm x, y, link strips and
/// contact centres, closure reference and contact points of "best", "alternatives" and "grasps".
/// Angles and lengths are unchanged.
nlohmann::json translate_result(const nlohmann::json& result_in_canonical_frame, Vec2 offset);

/// Hand dimensions by name: link_length_mm, strip_mm, joint_limits_deg, max/min_object_extent_mm.
nlohmann::json hand_json(const HandModel& hand);
/// Every effective parameter: hand, quality (with units), raster, resolution_mm, generator, search.
nlohmann::json params_json(const PlanParams& params);
/// vertices, area_mm2, centroid, bbox, max_radius_mm.
nlohmann::json object_json(const ObjectInfo& info);
/// What a GRASP's "closure" is computed against: the outline the planner plans (same frame as
/// its links), the torque reference (its area centroid), λ = 1 / max_radius and μ.
struct ClosureFrame {
  std::shared_ptr<const Outline> outline;
  Vec2 reference;
  double torque_scale = 1;
  double mu = kDefaultClosureMu;
};
ClosureFrame closure_frame(const Polygon& contour, double mu = kDefaultClosureMu);

/// The metrics object: form_closure, epsilon_frictionless, epsilon, mu, volume, torque_scale,
/// reference, contacts [{point, normal, link}].
nlohmann::json closure_json(const ClosureMetrics& m);

/// GRASP: pose, Q and its terms, the six links (strips, contacts) in the caller frame, and with
/// a ClosureFrame its "closure" metrics.
nlohmann::json grasp_json(const Grasp& grasp, const Planner& planner,
                          const ClosureFrame* closure = nullptr);

struct Timing {
  double total_ms = 0;
  double sweep_ms = 0;  ///< the search over approach angles (or the evaluations)
};
nlohmann::json timing_json(const Timing& t);

/// What a plan's answer must say beside its numbers: no enveloping grasp (why, and what to
/// change). Empty when the best grasp envelops the object.
std::vector<std::string> result_warnings(const SearchResult& result, const Planner& planner);

/// RESULT of a plan.
nlohmann::json result_json(const Planner& planner, const SearchResult& result,
                           const std::string& hash, const Timing& timing,
                           const ClosureFrame* closure = nullptr);

/// [[x, y], ...] as a polygon; nullopt if j is not an array of number pairs.
std::optional<Polygon> polygon_from_json(const nlohmann::json& j);
/// The polygon a RESULT of plan_image carries ("image.polygon"); nullopt for other RESULTs.
std::optional<Polygon> result_polygon(const nlohmann::json& result);

}  // namespace grasp::api
