#pragma once
/// The similar-part cache key and the similar hit (docs/method.md, "Similar parts"; docs/api.md,
/// "The cache"). The one home of what makes two plan requests the same grasp problem up to the
/// part's placement: a ShapeKey is everything but the outline's exact coordinates (the group)
/// plus a signature of the outline that rigid motion does not change.
///
/// A similar hit: a cached RESULT of another outline whose signature is near, aligned onto this
/// outline (core/shape_match.h) within kSimilarRmsMm / kSimilarMaxMm; its grasps moved into this
/// pose and scored there through Planner::evaluate, the code of POST /v1/grasps/evaluate
/// (feasible, enveloping, Q, q_robust over the palm offsets, closure all recomputed), run again
/// through Algorithm 1 only where they no longer hold, the best refined (Planner::refine, small
/// step and budget) and scored again; accepted only when the best is
/// feasible, envelops when the cached best did, and keeps Q >= kSimilarMinQRatio x the cached
/// best's Q. What is answered is this outline's own scores, never the cached numbers.

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/problem.h"
#include "grasp/api/service.h"
#include "grasp/core/shape_match.h"

namespace grasp::api {

/// Candidates: signature_distance at most this (relative).
inline constexpr double kSimilarSignatureBound = 0.06;
/// The same part: the aligned outlines' RMS distance at most this (mm)...
inline constexpr double kSimilarRmsMm = 0.12;
/// ...and their largest distance at most this (mm).
inline constexpr double kSimilarMaxMm = 1.5;
/// A similar hit keeps at least this share of the cached best grasp's Q.
inline constexpr double kSimilarMinQRatio = 0.97;
/// The refinement of a similar hit's best grasp: it starts at a refined optimum of the source
/// outline moved onto a nearly equal one, so a small first step (mm of hand travel, as
/// RefineParams::step_mm) and a small budget of scored poses find the new outline's nearby
/// optimum (docs/method.md, "Similar parts"). Never more than the request's own budget.
inline constexpr double kSimilarRefineStepMm = 0.5;
inline constexpr int kSimilarRefineEvaluations = 300;
/// The long way (when the short falls short of kSimilarMinQRatio): the cached best run through
/// Algorithm 1 again and refined from the generator's answer, with the request's first step and
/// at most this many poses: with 400, bench/similar_hits keeps every similar hit of its 93
/// (200 loses 4).
inline constexpr int kSimilarLongWayEvaluations = 400;
/// Relative width of an area bucket of the shared index (log scale).
inline constexpr double kSimilarBucketWidth = 0.05;

struct ShapeKey {
  /// "sha256:<64 hex>" of everything beside the outline that shapes the result: the effective
  /// parameters, the closure mu, the obstacles (canonical frame) and kAlgorithmVersion. Only
  /// keys of one group are compared.
  std::string group;
  ShapeSignature signature;
  /// The area bucket of the shared index (Redis): floor(ln(area) / ln(1 + kSimilarBucketWidth)).
  int bucket = 0;
};
ShapeKey shape_key(const PreparedPlan& plan);

/// The buckets a lookup reads: its own and the neighbour nearer to its area (an outline near a
/// bucket's edge may have been stored in the next one).
std::array<int, 2> lookup_buckets(const ShapeKey& key);
/// The name of a bucket of the shared index: "similar:<group>:<bucket>".
std::string index_name(const std::string& group, int bucket);

/// A signature as compact JSON text ([area, spectrum...]) and back (nullopt when malformed).
std::string signature_text(const ShapeSignature& s);
std::optional<ShapeSignature> parse_signature(std::string_view text);

/// What a cached RESULT (canonical frame, with object.polygon) offers a similar part.
struct SimilarSeed {
  std::string contour_hash;
  Polygon contour;              ///< canonical contour
  std::vector<HandPose> poses;  ///< best first, then the alternatives; canonical frame
  double best_q = 0;
  bool best_feasible = false;
  bool best_enveloping = false;
};
/// nullopt when the result lacks what a seed needs (an old or foreign value).
std::optional<SimilarSeed> similar_seed(const nlohmann::json& result_in_canonical_frame);

/// Whether plan may be answered from a similar part: "cache": {"similar"} and no obstacles (they
/// stay where they are in the part's frame while the part turns: another grasp problem).
bool similar_allowed(const PreparedPlan& plan);

/// The same part: an alignment within kSimilarRmsMm and kSimilarMaxMm.
bool same_part(const ShapeAlignment& alignment);

struct SimilarVerdict {
  bool accepted = false;
  /// The RESULT in plan's canonical frame, with its "similar" member; set when accepted.
  nlohmann::json result;
  std::string reason;  ///< why not, when not accepted
  double best_q = 0;   ///< the re-verified best grasp's Q
};
/// Moves seed's grasps by alignment into plan's canonical frame and re-verifies them on plan's
/// outline (exec spreads the poses): each scored as placed, run again through Algorithm 1 only
/// when it no longer holds (infeasible, or not enveloping when the cached best was); the best
/// refined (kSimilarRefineStepMm, kSimilarRefineEvaluations) when the request refines; the
/// search's choice among them (choose_grasps) is the answer.
/// A problem only when plan's outline cannot be planned at all (then a full plan says so too).
ApiResult<SimilarVerdict> verify_similar(const PreparedPlan& plan, const SimilarSeed& seed,
                                         const ShapeAlignment& alignment,
                                         const Executor& exec = serial_executor());

}  // namespace grasp::api
