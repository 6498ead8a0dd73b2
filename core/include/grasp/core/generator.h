#pragma once
/// The Grasp Generator, Algorithm 1 and eqs (9)-(12): for a fixed approach angle, finds the other
/// seven parameters by letting the overlap of hand and object push the links.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "grasp/core/hand.h"
#include "grasp/core/obstacles.h"
#include "grasp/core/outline.h"
#include "grasp/core/quality.h"
#include "grasp/core/raster.h"

namespace grasp {

enum class Implementation {
  kFast,     ///< per-row prefix sums of O over each strip's rows: O(rows) per strip
  kLiteral,  ///< section 3.1 to the letter: full images O and M, O + M, histogram, every iteration
};
const char* implementation_name(Implementation impl);

/// Histogram labels of Fig. 6: L(A_n) = 2 + 4n, L(B_n) = 4 + 4n; background 0, object alone 1.
/// A label m counts pixels outside the object, m + 1 pixels inside it.
inline constexpr int kHistogramSize = 26;
inline constexpr int label_inner(int link) {
  return 2 + 4 * link;
}
inline constexpr int label_outer(int link) {
  return 4 + 4 * link;
}

/// H of section 3.1 in units of kFull per pixel (exact integers for area-coverage images):
/// H[L] = Σ (kFull - O) and H[L + 1] = Σ O over the pixels of the region labelled L.
/// Regions overlap near joints; each region is counted on its own (docs/method.md).
using Histogram = std::array<int64_t, kHistogramSize>;

/// Counts the overlap of the object and the hand's twelve strips.
class OverlapCounter {
 public:
  virtual ~OverlapCounter() = default;
  /// Fills H for the hand placed as links. Bins 0 and 1 are left 0.
  virtual void count(const std::array<LinkFrame, kLinkCount>& links, Histogram& h) const = 0;
  /// Fills the bins the generator reads, H(L(A_n) + 1) and H(L(B_n) + 1), as count() does; the
  /// others may be left 0. The default calls count().
  virtual void count_forces(const std::array<LinkFrame, kLinkCount>& links, Histogram& h) const {
    count(links, h);
  }
  /// Whether no object pixel lies in any outer strip B_n (every H(L(B_n) + 1) of count() is 0).
  /// The default calls count_forces().
  virtual bool outer_clear(const std::array<LinkFrame, kLinkCount>& links) const {
    Histogram h;
    count_forces(links, h);
    for (int n = 0; n < kLinkCount; ++n) {
      if (h[static_cast<size_t>(label_outer(n) + 1)] != 0) return false;
    }
    return true;
  }
};

/// canvas_half_mm: half side of the literal method's square images, large enough to hold the
/// hand anywhere the generator can put it (see GraspGenerator::canvas_half_mm).
std::unique_ptr<OverlapCounter> make_counter(Implementation impl, const ObjectImage& object,
                                             double canvas_half_mm);

/// Constants and rules of the generator. Defaults in docs/method.md, with reasons.
struct GeneratorParams {
  Implementation implementation = Implementation::kFast;
  double alpha = 0.25;                 ///< α, degrees per force unit (eqs 10-11)
  double beta = 10.0;                  ///< β, degrees per force unit (eqs 10-11), α << β
  double lambda = 0.25;                ///< λ, mm per force unit (eq. 12)
  double mu = 10.0;                    ///< μ, mm per force unit (eq. 12), λ << μ
  double gamma = 0.4;                  ///< γ, mm of palm travel per degree of residual (eq. 12)
  double max_step_fraction = 2.0;      ///< cap on any hand point's travel per iteration, in h
  double contact_step_fraction = 0.2;  ///< the cap of a part (palm, finger) touching the object
  double approach_fraction = 0.2;      ///< a free part moves at most this share of its clearance
  /// A part that touches nothing may move up to this many times its eq. (10)-(12) step, within
  /// its clearance cap: free links close faster along the same direction (1 = off).
  double free_speedup = 4.0;
  /// A part that touches nothing advances along its eq. (10)-(12) step by conservative
  /// advancement on the clearance map: up to this many rounds, each moving it by its clearance
  /// less the contact cap, so it arrives near its first contact in one iteration instead of
  /// creeping there; never slower than the caps above. 0 (the default): off. 4 takes 1.47x fewer
  /// iterations per angle (docs/method.md).
  int advance_rounds = 0;
  double advance_max_steps = 50;  ///< at most this many times its step in one iteration
  double stop_threshold = 0.02;   ///< stop when Σ|Δθ| (deg) + |Δx| + |Δy| (mm) falls below
  int min_iterations = 10;
  int max_iterations = 1000;         ///< cap of the main loop
  int decay_after = 300;             ///< iteration after which all gains decay
  double decay_rate = 0.99;          ///< gain factor per iteration after decay_after
  double gain_recovery = 1.0;        ///< gain factor per iteration without reversal (<= 1 gain)
  double start_clearance_mm = 5.0;   ///< start gap between object and palm's inner surface
  int feasibility_iterations = 200;  ///< cap of the final outward-only pass
  /// Where the flat open start pose overlaps an obstacle, start from a pre-shape that fits the
  /// free space instead (GraspGenerator::fitted_start, docs/method.md, "Obstacles").
  bool fit_starts = true;
  /// A fitted start keeps every strip at least this far (mm, on the clearance map) from the
  /// object and the obstacles, and no strip meets an obstacle's exact polygon.
  double fit_clearance_mm = 1.0;
  MaybeError validate() const;
};

/// What the refinement stage (Planner::refine, docs/method.md) did to a grasp.
struct Refinement {
  bool refined = false;        ///< the refinement ran on this grasp (it may have found nothing)
  double q_before = 0;         ///< Q of the pose it started from
  double q_robust_before = 0;  ///< q_robust of the pose it started from
  int evaluations = 0;         ///< poses scored (GraspGenerator::evaluate calls)
  int accepted = 0;            ///< moves that improved the rank score and were kept
};

/// One grasp: the pose, its quality and contacts (object frame).
struct Grasp {
  double approach_deg = 0;
  HandPose pose;
  QualityTerms quality;
  Contacts contacts;
  bool feasible = false;    ///< GraspGenerator::feasible: no object in B_n, no obstacle overlap
  bool enveloping = false;  ///< palm, index finger and thumb all touch the object (outline.h)
  bool converged = false;   ///< the main loop met the stopping rule before its cap
  int iterations = 0;       ///< main loop + feasibility pass
  /// The robust score (docs/method.md): the lowest Q of this grasp, its palm moved by
  /// ±SearchParams::robust_offset_mm and, in a search, its neighbouring approaches. <= Q. Set by
  /// Planner::search (window and offsets) and Planner::evaluate (offsets only); 0 otherwise.
  double q_robust = 0;
  /// Step-control gains where the main loop ended (joints by number, then the palm), in (0, 1]:
  /// what a warm start from this grasp carries on.
  std::array<double, kLinkCount + 1> gains = {1, 1, 1, 1, 1, 1, 1};
  /// Where the run that ended here started: false, the sweep's run at this approach (Algorithm 1
  /// from the open hand, or from the neighbour's grasp under warm_start); true, a replan's grasp
  /// on a perturbed copy, moved back into this object's frame and settled here (Planner::search).
  bool from_replan = false;
  /// The run started from a pose of the free-space search (docs/method.md, "Obstacles"): a palm
  /// pose sampled between the obstacles, fingers pre-shaped to fit; then refined.
  bool from_free_space = false;
  Refinement refinement;
};

/// How far from the object's centroid (mm) any point of the hand can be in a pose the generator
/// reaches: the palm within its start distance (object radius + h + start clearance), plus half
/// the palm, the longer finger and two strips, plus a pixel. Obstacles beyond it cannot touch the
/// hand of a plan (docs/method.md).
double hand_reach_mm(const HandModel& hand, const GeneratorParams& params, double object_radius_mm,
                     double resolution_mm);

/// Algorithm 1 for one object image; reusable across approach angles and threads (const).
class GraspGenerator {
 public:
  /// object: the raster that moves the links; outline: the same object's exact outline (same
  /// frame), which the contacts and Q are measured on. obstacles (same frame, or null): what the
  /// hand must not overlap. All must outlive the generator.
  /// object_radius_mm: largest distance from the origin (centroid) to the contour.
  GraspGenerator(const ObjectImage& object, const Outline& outline, double object_radius_mm,
                 const HandModel& hand, const GeneratorParams& params, const QualityParams& quality,
                 const Obstacles* obstacles = nullptr);
  /// The feasibility rule, for every pose any stage scores: no object in any outer strip B_n
  /// (h as count() fills it for links) and no obstacle overlapping either strip of any link
  /// (exact polygons).
  bool feasible(const std::array<LinkFrame, kLinkCount>& links, const Histogram& h) const;
  /// Whether some obstacle overlaps either strip of link n (exact polygons).
  bool obstacle_overlaps(const LinkFrame& link) const;
  /// No link overlaps an obstacle (the second half of feasible()).
  bool clear_of_obstacles(const std::array<LinkFrame, kLinkCount>& links) const;
  /// Runs Algorithm 1 at approach angle θp (degrees) from start_for(θp).
  Grasp run(double approach_deg) const;
  /// Runs Algorithm 1 from a given pose (its palm angle is the approach angle), e.g. a warm start
  /// from a neighbouring angle's grasp, with step-control gains to start from (Grasp::gains;
  /// each clamped to (0, 1], all 1 by default).
  Grasp run_from(const HandPose& start,
                 const std::array<double, kLinkCount + 1>& gains = {1, 1, 1, 1, 1, 1, 1}) const;
  /// Scores a pose as given (no motion): contacts, Q, feasibility.
  Grasp evaluate(const HandPose& pose) const;
  /// evaluate without the feasibility (left false): contacts, enveloping and Q from the outline
  /// alone, for a caller that may not need the raster's counts (refinement rejects most poses on
  /// their Q). evaluate(p) is score(p) with feasible = feasible(p).
  Grasp score(const HandPose& pose) const;
  /// score(pose) when no contact is deeper than max_depth_mm (depth_mm), else nullopt, found
  /// as soon as one is: the links are measured from first_link on (the refinement's likeliest
  /// to go too deep first), so a pose that fails costs what its first links cost.
  std::optional<Grasp> score_within(const HandPose& pose, double max_depth_mm,
                                    int first_link) const;
  /// The feasibility rule for a pose (the counts of its links on the raster).
  bool feasible(const HandPose& pose) const;
  /// H for a pose (tests compare implementations with it).
  void histogram(const HandPose& pose, Histogram& h) const;
  /// Start pose of Algorithm 1 at θp: palm start_distance_mm() from the centroid, joints 0.
  HandPose start_pose(double approach_deg) const;
  /// The start run() takes: start_pose(θp), unless that pose overlaps an obstacle (exact
  /// polygons) and GeneratorParams::fit_starts holds; then fitted_start(θp) when it finds one.
  HandPose start_for(double approach_deg) const;
  /// A pre-shape at θp that fits the free space: the palm moved from start_pose by the smallest
  /// offset (toward the object and along the palm, 2.5 mm lattice) at which it is clear, each
  /// finger curled (all its joints at one angle, 7.5° steps) no more than it must be to be clear:
  /// clear means every strip of the part at least fit_clearance_mm from object and obstacles on
  /// the clearance map and meeting no obstacle polygon. nullopt when no offset fits.
  std::optional<HandPose> fitted_start(double approach_deg) const;
  /// pose (its palm kept) with each finger curled to the first clear curl found from its
  /// *_from_deg curl up to 90°, then down to 0 (7.5° steps), when the palm is clear too (clear as
  /// for fitted_start); nullopt otherwise. The free-space search's pre-shapes.
  std::optional<HandPose> fit_fingers(HandPose pose, double index_from_deg,
                                      double thumb_from_deg) const;
  double start_distance_mm() const;
  /// Half side of the literal images: any hand point with the palm within start distance.
  double canvas_half_mm() const;

 private:
  const ObjectImage& object_;
  const Outline& outline_;
  double radius_;
  HandModel hand_;
  GeneratorParams params_;
  QualityParams quality_;
  const Obstacles* obstacles_ = nullptr;
  std::unique_ptr<OverlapCounter> counter_;
  std::unique_ptr<OverlapCounter> obstacle_counter_;  ///< null when no obstacle is within reach
  /// score and feasible for links already placed (evaluate places them once for both).
  Grasp score(const HandPose& pose, const std::array<LinkFrame, kLinkCount>& links) const;
  /// g's approach, pose, enveloping and Q from pose and g.contacts.
  void scored(const HandPose& pose, Grasp& g) const;
  bool counted_feasible(const std::array<LinkFrame, kLinkCount>& links) const;
  /// The step control's clearance map, built by the first run (scoring poses never needs it).
  const class ClearanceMap& clearance() const;
  struct LazyClearance;
  std::shared_ptr<LazyClearance> clearance_;
};

}  // namespace grasp
