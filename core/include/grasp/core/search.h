#pragma once
/// The Search Algorithm (Algorithm 2) and the one-call front end.

#include <cstddef>
#include <functional>
#include <memory>
#include <vector>

#include "grasp/core/generator.h"

namespace grasp {
namespace detail {
struct RefineContext;
}

/// What ranks the best grasp and the alternatives after feasible and enveloping.
enum class Rank {
  kQRobust,  ///< the robust score Grasp::q_robust, then Q (our addition, docs/method.md)
  kQ,        ///< Q alone, as in the paper
};
const char* rank_name(Rank rank);

/// Which approaches a search runs (docs/method.md, "Search modes").
enum class SearchMode {
  /// Every approach of the grid coarsely, then every approach the ranking needs: the windows of
  /// the grasps that can still be chosen, again until they are complete.
  kFast,
  /// Every approach of from_deg..to_deg by step_deg (Algorithm 2 as the paper runs it).
  kExhaustive,
};
const char* search_mode_name(SearchMode mode);

/// The refinement stage after the generator (our addition, docs/method.md): a deterministic
/// pattern search of the rank score over the palm pose and the joint angles, which keeps only
/// poses that are feasible, enveloping, no deeper in the object than the start, within the joint
/// limits and not worse in closure (form closure kept when the start has it).
struct RefineParams {
  bool enabled = true;  ///< search.refine: a search refines the grasps that can still be chosen
  int max_evaluations = 1000;  ///< search.refine_evaluations: poses scored per grasp, at most
  double step_mm = 1.5;        ///< first step: travel of the farthest hand point a move causes, mm
  double min_step_mm = 0.02;   ///< stop once the step has shrunk below this, mm
  int random_directions = 32;  ///< seeded random directions polled beside the 16 coordinate ones
  /// In a search: grasps refined at most (the top ones by rank score at distinct approaches,
  /// then any whose score could still overtake, see max_gain).
  int max_grasps = 8;
  /// In a search: a grasp is refined too when its score times (1 + max_gain) reaches the lowest
  /// refined score among the chosen ones: the largest relative gain refinement is expected to
  /// find (measured gains: docs/method.md).
  double max_gain = 0.25;
  MaybeError validate() const;
};

/// The free-space search (our addition, docs/method.md, "Obstacles"): where obstacles lie near
/// the part and the sweep (refined) gives no feasible enveloping grasp, or one with Q below
/// below_q, palm poses are sampled around the part between the obstacles with fitted finger
/// pre-shapes, Algorithm 1 runs from each, and the best enveloping grasps are refined.
struct FreeSpaceParams {
  bool enabled = true;
  double below_q = 0.9;    ///< runs when the best grasp's Q is below this (or it does not envelop)
  int samples = 720;       ///< palm poses drawn (those clear of everything are run)
  int refine_grasps = 6;   ///< the best enveloping runs refined (RefineParams), at most
  unsigned seed = 28061u;  ///< of the sampling's std::mt19937
  MaybeError validate() const;
};

/// What the free-space search did in a search (all 0 when it did not run).
struct FreeSpaceReport {
  bool ran = false;
  int sampled = 0;     ///< palm poses drawn
  int runs = 0;        ///< of them clear of object and obstacles with fitted fingers: run
  int enveloping = 0;  ///< runs that ended feasible and enveloping
  int refined = 0;     ///< grasps refined
};

/// Approach angles θp = from, from + step, ... <= to (degrees).
struct SearchParams {
  SearchMode mode = SearchMode::kFast;  ///< search.mode
  /// Fast mode's first pass runs every approach this far apart (rounded to a multiple of
  /// step_deg); 1 step or under, or a warm start, runs every approach as kExhaustive does.
  double coarse_step_deg = 5;
  double from_deg = 0;
  double to_deg = 359;
  double step_deg = 1;
  int alternatives = 3;                    ///< top-k other grasps at distinct approach angles
  double alternative_separation_deg = 15;  ///< alternatives lie at least this far apart
  /// Start each angle from the previous angle's grasp, turned by the step (within a chunk of
  /// warm_chunk consecutive angles; chunks start cold). Fixed chunks keep results independent of
  /// the thread count. Off by default: every angle starts from the paper-style open hand.
  bool warm_start = false;
  int warm_chunk = 15;
  /// A warm start carries the neighbour's step-control gains on, raised to at least this (1:
  /// every warm start begins with full gains).
  double warm_gain_floor = 1.0;
  Rank rank = Rank::kQRobust;
  /// q_robust takes the lowest Q over the approaches within ± this on the curve (degrees); none
  /// when step_deg is larger (then only the palm offsets). 0: no neighbours.
  double robust_window_deg = 3;
  /// q_robust takes the lowest Q over the grasp's palm moved by ± this along the palm and across
  /// it (mm, joints unchanged), scored as placed. 0: no offsets.
  double robust_offset_mm = 0.5;
  /// q_robust takes the lowest Q of this many replans of the approach on perturbed copies of the
  /// object (turned by ±robust_replan_turn_deg about the centroid and shifted by a sub-pixel
  /// amount, so the raster differs as a new capture's does), each run by Algorithm 1 from the open
  /// hand. Done for the top-ranked approaches only, until the chosen ones are checked. 0: none.
  int robust_replans = 8;
  double robust_replan_turn_deg = 0.5;
  /// Approaches checked by replans at most, in rank order (the rest keep their score).
  int robust_replan_candidates = 48;
  RefineParams refine;
  FreeSpaceParams free_space;
  int max_angles = 36000;
  int max_alternatives = 32;
  int angle_count() const;
  double angle(int k) const { return from_deg + k * step_deg; }
  MaybeError validate() const;
};

/// Runs body(0..n-1), possibly in parallel; returns when all are done. Injected by the caller:
/// the core owns no threads.
using Executor = std::function<void(std::size_t n, const std::function<void(std::size_t)>& body)>;
/// Runs on the calling thread.
Executor serial_executor();
/// Returns true when the search must stop (deadline, client gone).
using StopPredicate = std::function<bool()>;

/// Everything that shapes a plan, with defaults.
struct PlanParams {
  HandModel hand;
  QualityParams quality;
  RasterParams raster;
  GeneratorParams generator;
  SearchParams search;
  MaybeError validate() const;
};

struct ObjectInfo {
  int vertices = 0;
  double area_mm2 = 0;
  Vec2 centroid;             ///< caller frame, mm
  Box bbox;                  ///< caller frame, mm
  double max_radius_mm = 0;  ///< largest centroid-to-contour distance
};

struct CurvePoint {
  double approach_deg = 0;
  double q = 0;
  double q_robust = 0;  ///< Grasp::q_robust of this approach's grasp
  bool feasible = false;
  bool enveloping = false;
  int iterations = 0;
};

/// The search's answer. Grasps in the caller's frame.
struct SearchResult {
  Grasp best;
  std::vector<Grasp> alternatives;
  std::vector<CurvePoint> curve;
  FreeSpaceReport free_space;  ///< what the free-space search did (docs/method.md, "Obstacles")
};

/// Indices of the obstacles that could touch the hand of a plan for contour (all in one frame):
/// those that meet the disc of hand_reach_mm about the contour's area centroid. The rest cannot
/// change a plan. Empty when the contour is not a valid polygon. Planner::create and the results
/// cache's key both use this one rule.
std::vector<std::size_t> obstacles_near(const Polygon& contour, const PlanParams& params,
                                        const std::vector<Polygon>& obstacles);

/// Engine: validated object and image, reusable for many searches and evaluations.
class Planner {
 public:
  /// obstacles: polygons in the contour's frame no strip of the hand may overlap (obstacles.h);
  /// each must be a valid polygon (clean_polygon), else kInvalidArgument naming it.
  static Result<Planner> create(const Polygon& contour, const PlanParams& params,
                                const std::vector<Polygon>& obstacles = {});
  /// Algorithm 2 over params.search. kCancelled if stop fired.
  Result<SearchResult> search(const Executor& exec = serial_executor(),
                              const StopPredicate& stop = {}) const;
  /// Scores a pose given in the caller frame, unmoved.
  Grasp evaluate(const HandPose& pose_caller) const;
  /// Runs the generator at one angle (caller frame result).
  Grasp generate(double approach_deg) const;
  /// The refinement stage (RefineParams, docs/method.md) from a grasp in the caller frame, e.g. a
  /// generator grasp or a cached one: its pose is scored again first. Returns the best pose found
  /// (caller frame) with Q, q_robust (palm offsets only, as evaluate) and Grasp::refinement; the
  /// start scored again, with refinement.refined false, when the start is not feasible and
  /// enveloping. Refines whatever params().search.refine.enabled says (that flag is whether a
  /// search refines). approach_deg, converged, iterations and gains are the start's. Ranks by
  /// params().search.rank. When stop fires it returns the best pose accepted so far.
  Grasp refine(const Grasp& start_caller_frame, const StopPredicate& stop = {}) const;
  /// The same with these refinement parameters in place of params().search.refine's (a similar
  /// hit's short and long ways on one planner). kInvalidArgument when rp does not validate.
  Result<Grasp> refine(const Grasp& start_caller_frame, const RefineParams& rp,
                       const StopPredicate& stop = {}) const;
  const ObjectInfo& object() const { return info_; }
  const PlanParams& params() const { return params_; }
  const ObjectImage& image() const { return *image_; }
  /// The exact outline contacts are measured on (object frame: centroid at the origin).
  const Outline& outline() const { return *outline_; }
  const GraspGenerator& generator() const { return *generator_; }
  /// Link frames of a grasp (caller frame).
  std::array<LinkFrame, kLinkCount> links(const Grasp& g) const;
  /// The obstacles near the object (obstacles_near), cleaned, in the caller frame.
  const std::vector<Polygon>& near_obstacles() const { return near_; }

 private:
  Planner() = default;
  Grasp to_caller(Grasp g) const;
  detail::RefineContext refine_context() const;
  Grasp refine_with(const detail::RefineContext& ctx, const Grasp& start_caller_frame,
                    const StopPredicate& stop) const;
  /// Refines, in place (object frame), the grasps that can still be chosen; false if stopped.
  bool refine_chosen(std::vector<Grasp>& all, const std::vector<double>& cap, const Executor& exec,
                     const StopPredicate& stop) const;
  /// The replans of the top-ranked grasps on the perturbed copies: lowers replan_cap by their
  /// terms, replaces a grasp (and its offset score) by one settled here from a replan's better
  /// pose, and sets q_robust = min(offset, window, replan_cap); false if stopped.
  /// checked marks the approaches already replanned (at most robust_replan_candidates in all);
  /// ran, when given, the approaches the search has run (the others are no neighbours).
  bool check_replans(std::vector<Grasp>& all, std::vector<double>& offset,
                     std::vector<double>& replan_cap, std::vector<char>& checked,
                     const std::vector<char>* ran, const Executor& exec,
                     const StopPredicate& stop) const;
  /// SearchMode::kFast (search() otherwise sweeps every approach).
  Result<SearchResult> search_fast(const Executor& exec, const StopPredicate& stop) const;
  /// The free-space search (free_space_search.h), in either mode, where obstacles are near and
  /// the chosen best grasp (grasps[chosen.front()]) is infeasible, does not envelop or is below
  /// free_space.below_q: its grasps join `grasps`, the choice is taken again and out.free_space
  /// says what it did; false if stopped.
  bool add_free_space(std::vector<Grasp>& grasps, std::vector<std::size_t>& chosen,
                      SearchResult& out, const Executor& exec, const StopPredicate& stop) const;
  /// Runs the generator from the open hand at the approaches of which (indices of the grid),
  /// setting all[k], ran[k] and the palm-offset score offset[k]; false if stopped.
  bool run_approaches(const std::vector<std::size_t>& which, std::vector<Grasp>& all,
                      std::vector<double>& offset, std::vector<char>& ran, const Executor& exec,
                      const StopPredicate& stop) const;
  /// A perturbed copy of the object for the replans: its raster, outline, obstacles, generator.
  struct Replica {
    double turn_deg = 0;
    Vec2 shift;  ///< where the copy moves the centroid (after the turn), mm
    std::shared_ptr<ObjectImage> image;
    std::shared_ptr<Outline> outline;
    std::shared_ptr<Obstacles> obstacles;
    std::shared_ptr<GraspGenerator> generator;
  };
  /// The replicas, built by the first search that needs them (evaluate and refine do not).
  struct Replicas;
  const std::vector<Replica>& replicas() const;
  PlanParams params_;
  ObjectInfo info_;
  std::shared_ptr<ObjectImage> image_;
  std::shared_ptr<Outline> outline_;
  std::shared_ptr<GraspGenerator> generator_;
  std::shared_ptr<Obstacles> obstacles_;  ///< object frame; null without obstacles
  std::vector<Polygon> near_;
  std::shared_ptr<Replicas> replicas_;
};

/// The search's choice among grasps (e.g. grasps carried over from a similar part and scored
/// again): indices of the best by the ranking of params.rank (feasible, enveloping, then the rank
/// score; ties keep the lower index), then up to sp.alternatives others that are feasible, have
/// Q > 0, envelop when the best does and lie alternative_separation_deg apart. Empty for none.
std::vector<std::size_t> choose_grasps(const std::vector<Grasp>& grasps, const SearchParams& sp);

/// One call: validate, rasterise, search.
Result<SearchResult> plan_grasp(const Polygon& contour, const PlanParams& params = {},
                                const Executor& exec = serial_executor(),
                                const StopPredicate& stop = {},
                                const std::vector<Polygon>& obstacles = {});

}  // namespace grasp
