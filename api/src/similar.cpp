#include "grasp/api/similar.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>

#include "grasp/api/elapsed.h"
#include "grasp/api/response.h"
#include "grasp/api/sha256.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string similar_group(const PreparedPlan& plan) {
  Sha256 h;
  h.update("graspd similar group\nalgorithm ");
  h.update(kAlgorithmVersion);
  h.update("\nparams ");
  h.update(params_json(plan.params).dump());
  h.update("\nclosure mu " + json(plan.closure_mu).dump() + "\n");
  // Obstacles sit in the part's canonical frame: they do not turn with another placement of it,
  // so only the same layout could share results (graspd does not look for similar parts of
  // requests with obstacles at all, see similar_allowed).
  for (const Polygon& o : plan.obstacles) {
    h.update("obstacle " + std::to_string(o.size()) + "\n");
    for (const Vec2& v : o) h.update(json(v.x).dump() + " " + json(v.y).dump() + "\n");
  }
  return "sha256:" + to_hex(h.digest());
}

double bucket_position(double area_mm2) {
  return std::log(area_mm2) / std::log1p(kSimilarBucketWidth);
}

const json* member(const json& j, const char* name) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(name);
  return it == j.end() ? nullptr : &*it;
}

double number_or(const json* j, double fallback) {
  return j != nullptr && j->is_number() ? j->get<double>() : fallback;
}

/// A GRASP's pose (palm and joints_deg as grasp_json writes them), or nullopt.
std::optional<HandPose> pose_of(const json& g) {
  const json* palm = member(g, "palm");
  const json* joints = member(g, "joints_deg");
  if (palm == nullptr || joints == nullptr) return std::nullopt;
  const json* index = member(*joints, "index");
  const json* thumb = member(*joints, "thumb");
  if (index == nullptr || thumb == nullptr || !index->is_array() || index->size() != 3 ||
      !thumb->is_array() || thumb->size() != 2) {
    return std::nullopt;
  }
  HandPose p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.palm = {number_or(member(*palm, "x"), nan), number_or(member(*palm, "y"), nan)};
  p.palm_angle_deg = number_or(member(*palm, "angle_deg"), nan);
  for (std::size_t k = 0; k < 3; ++k) p.joint_deg[k] = number_or(&(*index)[k], nan);
  for (std::size_t k = 0; k < 2; ++k) p.joint_deg[4 + k] = number_or(&(*thumb)[k], nan);
  const bool finite = std::isfinite(p.palm.x) && std::isfinite(p.palm.y) &&
                      std::isfinite(p.palm_angle_deg) &&
                      std::all_of(p.joint_deg.begin(), p.joint_deg.end(),
                                  [](double v) { return std::isfinite(v); });
  if (!finite) return std::nullopt;
  return p;
}

/// Whether a carried-over grasp can be answered as it stands: feasible, and enveloping when the
/// cached best was.
bool holds(const Grasp& g, bool must_envelop) {
  return g.feasible && (g.enveloping || !must_envelop);
}

/// The order of the answer among the re-verified grasps (index 0 the cached best): those that
/// still hold in the cached order, then the rest as the search ranks them (choose_grasps). The
/// cached order is the source sweep's ranking, made with q_robust's window of neighbouring
/// approaches, which a similar hit does not run again (its q_robust has the palm offsets only):
/// ranked afresh on the offsets alone, a grasp the window had put below the best could overtake it.
std::vector<std::size_t> answer_order(const std::vector<Grasp>& grasps, bool must_envelop,
                                      const SearchParams& sp) {
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < grasps.size(); ++k) {
    if (holds(grasps[k], must_envelop)) order.push_back(k);
  }
  for (std::size_t k : choose_grasps(grasps, sp)) {
    if (std::find(order.begin(), order.end(), k) == order.end()) order.push_back(k);
  }
  return order;
}

/// The answer: the best first in answer_order, then up to sp.alternatives others in that order
/// by the search's rules (feasible, Q > 0, enveloping when the best is, and
/// alternative_separation_deg apart); the curve holds the re-verified approaches only, in angle
/// order (no sweep was run).
SearchResult choose(std::vector<Grasp> grasps, bool must_envelop, const SearchParams& sp) {
  SearchResult out;
  const std::vector<std::size_t> order = answer_order(grasps, must_envelop, sp);
  out.best = grasps[order.front()];
  std::vector<double> taken = {out.best.approach_deg};
  for (std::size_t k : order) {
    if (static_cast<int>(out.alternatives.size()) >= sp.alternatives) break;
    const Grasp& g = grasps[k];
    if (k == order.front() || !g.feasible || g.quality.q <= 0) continue;
    if (out.best.enveloping && !g.enveloping) continue;
    const bool far = std::all_of(taken.begin(), taken.end(), [&](double a) {
      return std::abs(std::remainder(a - g.approach_deg, 360.0)) >= sp.alternative_separation_deg;
    });
    if (!far) continue;
    out.alternatives.push_back(g);
    taken.push_back(g.approach_deg);
  }
  std::sort(grasps.begin(), grasps.end(),
            [](const Grasp& a, const Grasp& b) { return a.approach_deg < b.approach_deg; });
  for (const Grasp& g : grasps) {
    out.curve.push_back(
        {g.approach_deg, g.quality.q, g.q_robust, g.feasible, g.enveloping, g.iterations});
  }
  return out;
}

/// Algorithm 1 run again from pose (the search's warm start: links that now reach into an outer
/// strip are let out, links that lost contact close again), scored by Planner::evaluate.
Grasp rerun(const Planner& planner, const HandPose& pose) {
  const Vec2 centroid = planner.object().centroid;
  HandPose start = pose;
  start.palm = start.palm - centroid;  // the generator's frame
  HandPose found = planner.generator().run_from(start).pose;
  found.palm = found.palm + centroid;
  return planner.evaluate(found);
}

/// The nudges of a moved pose that no longer holds, smallest first: each finger joint turned by
/// this many degrees either way, and the palm moved along its approach by half as many mm either
/// way. The generator's feasibility pass leaves links at the edge of their outer strips, so a
/// tenth of a millimetre of new edge puts one inside (or takes a contact away); nudged a little,
/// it is out again (or touches again).
inline constexpr std::array<double, 4> kNudgeDeg = {0.1, 0.25, 0.5, 1.0};

/// The moved pose nudged (kNudgeDeg): at the smallest nudge at which some one of them makes it
/// hold, the one of those with the highest Q, scored by Planner::evaluate; nullopt when none
/// holds.
std::optional<Grasp> nudged(const Planner& planner, const HandPose& moved, bool must_envelop) {
  const HandModel& hand = planner.params().hand;
  HandPose in_frame = moved;  // the generator's frame (centroid at the origin)
  in_frame.palm = in_frame.palm - planner.object().centroid;
  const Vec2 approach = unit_deg(moved.palm_angle_deg);
  for (const double size : kNudgeDeg) {
    std::optional<HandPose> best;
    double best_q = 0;
    const auto consider = [&](const HandPose& pose) {
      // No palm offsets yet, and the raster's counts only for a pose that would be kept.
      Grasp g = planner.generator().score(pose);
      if (must_envelop && !g.enveloping) return;
      if (best && g.quality.q <= best_q) return;
      if (!planner.generator().feasible(pose)) return;
      best = pose;
      best_q = g.quality.q;
    };
    for (const double sign : {-1.0, 1.0}) {
      for (const int n : kJoints) {
        const auto j = static_cast<std::size_t>(n);
        HandPose p = in_frame;
        p.joint_deg[j] =
            std::clamp(p.joint_deg[j] + sign * size, hand.joint_min_deg[j], hand.joint_max_deg[j]);
        consider(p);
      }
      HandPose p = in_frame;
      p.palm = p.palm + (0.5 * sign * size) * approach;
      consider(p);
    }
    if (best) {
      best->palm = best->palm + planner.object().centroid;
      return planner.evaluate(*best);
    }
  }
  return std::nullopt;
}

/// A cached grasp on the new outline as placed: its pose moved with the part and scored
/// (Planner::evaluate, the code of POST /v1/grasps/evaluate) in placed; when that is infeasible or
/// stops enveloping, the same pose nudged (kNudgeDeg). The grasp that holds, or nullopt.
std::optional<Grasp> as_placed(const Planner& planner, const HandPose& moved, bool must_envelop,
                               Grasp& placed) {
  placed = planner.evaluate(moved);
  if (holds(placed, must_envelop)) return placed;
  return nudged(planner, moved, must_envelop);
}

/// A cached grasp other than the best on the new outline, the cheapest way that holds: as_placed,
/// else Algorithm 1 again from the moved pose (rerun).
Grasp carry_over(const Planner& planner, const HandPose& moved, bool must_envelop) {
  Grasp placed;
  if (auto out = as_placed(planner, moved, must_envelop, placed)) return *out;
  return rerun(planner, moved);
}

/// Algorithm 1's runs for the cached best: again from its moved pose (rerun), and from the open
/// hand at the moved approach and at 1 degree either side, as the sweep runs it. The best's
/// carry-over falls back on the first two; the long way starts from all of them.
struct Runs {
  Grasp rerun;
  std::array<Grasp, 3> generated;  ///< at the moved approach -1, 0 and +1 degree, scored
};

/// The runs side by side on exec.
Runs run_all(const Planner& planner, const HandPose& moved, const Executor& exec) {
  Runs out;
  exec(4, [&](std::size_t k) {
    if (k == 0) {
      out.rerun = rerun(planner, moved);
    } else {
      const double d = static_cast<double>(k) - 2.0;  // -1, 0, +1 degree
      out.generated[k - 1] = planner.evaluate(planner.generate(moved.palm_angle_deg + d).pose);
    }
  });
  return out;
}

/// The cached best on the new outline when as_placed found nothing that holds: the rerun when it
/// holds, else the best of the placed pose, the rerun and the open hand's grasp at the moved
/// approach by the search's ranking.
Grasp settle_best(const Planner& planner, const Grasp& placed, const Runs& runs,
                  bool must_envelop) {
  if (holds(runs.rerun, must_envelop)) return runs.rerun;
  const std::vector<Grasp> tried = {placed, runs.rerun, runs.generated[1]};
  return tried[choose_grasps(tried, planner.params().search).front()];
}

/// g refined on the planner's outline with rp and the pose found scored by Planner::evaluate.
Grasp refined(const Planner& planner, const Grasp& g, const RefineParams& rp) {
  auto r = planner.refine(g, rp);
  if (!r) return g;  // rp comes from validated request parameters: not reached
  Grasp out = planner.evaluate(r->pose);
  out.refinement = r->refinement;
  return out;
}

/// Whether a plan of these parameters refines its grasps: then a similar hit refines its best.
bool refines(const PlanParams& p) {
  return p.search.refine.enabled && p.search.refine.max_evaluations > 0;
}

/// The verification's planner parameters: the request's, ranked by Q, without replans (only a
/// search's ranking takes them).
PlanParams similar_params(const PlanParams& request) {
  PlanParams p = request;
  p.search.rank = Rank::kQ;
  p.search.robust_replans = 0;
  return p;
}

/// The short way's refinement: the request's, with a small first step and budget (never more
/// than the request's own budget).
RefineParams short_refine(const PlanParams& request) {
  RefineParams r = request.search.refine;
  r.step_mm = std::min(r.step_mm, kSimilarRefineStepMm);
  r.min_step_mm = std::min(r.min_step_mm, r.step_mm);
  r.max_evaluations = std::min(r.max_evaluations, kSimilarRefineEvaluations);
  return r;
}

/// The long way's refinement: the request's first step and budget, at most
/// kSimilarLongWayEvaluations poses.
RefineParams long_refine(const PlanParams& request) {
  RefineParams r = request.search.refine;
  r.max_evaluations = std::min(r.max_evaluations, kSimilarLongWayEvaluations);
  return r;
}

/// The cached best the long way, when the short one fell short: its placed pose and the runs,
/// the best of them by the search's ranking refined (long_refine) and scored again.
Grasp thorough(const Planner& planner, const Grasp& placed, const Runs& runs,
               const RefineParams& rp, bool refine) {
  const std::vector<Grasp> tried = {placed, runs.rerun, runs.generated[0], runs.generated[1],
                                    runs.generated[2]};
  const Grasp& best = tried[choose_grasps(tried, planner.params().search).front()];
  return refine ? refined(planner, best, rp) : best;
}

/// Jobs that the pool's workers share: whoever reaches a job first runs it, and one that needs a
/// job another worker is running waits for it to end (that worker is busy with it, so the wait
/// ends: jobs only need jobs before them in a graph without cycles). Each worker goes through
/// every job in an order of its own, so one worker alone runs them all.
class SharedJobs {
 public:
  explicit SharedJobs(std::size_t n) : body_(n), state_(std::make_unique<std::atomic<int>[]>(n)) {
    for (std::size_t j = 0; j < n; ++j) state_[j].store(kFree);
  }

  /// What job j does (set before any worker starts).
  void set(std::size_t j, std::function<void()> body) { body_[j] = std::move(body); }

  /// Runs job j, or waits until it has run.
  void ensure(std::size_t j) {
    int free = kFree;
    if (state_[j].compare_exchange_strong(free, kRunning)) {
      try {
        body_[j]();
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        state_[j].store(kDone);
      }
      done_.notify_all();
      return;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return state_[j].load() == kDone; });
  }

  /// The first exception a job threw, thrown again (after every worker is done).
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr int kFree = 0, kRunning = 1, kDone = 2;
  std::vector<std::function<void()>> body_;
  std::unique_ptr<std::atomic<int>[]> state_;
  std::mutex mutex_;
  std::condition_variable done_;
  std::exception_ptr error_;
};

bool good_enough(const Grasp& best, const SimilarSeed& seed) {
  return best.feasible && (best.enveloping || !seed.best_enveloping) &&
         best.quality.q >= kSimilarMinQRatio * seed.best_q;
}

std::string why_not(const Grasp& best, const SimilarSeed& seed) {
  if (!best.feasible) return "no re-verified grasp is feasible on this outline";
  if (seed.best_enveloping && !best.enveloping) return "no re-verified grasp envelops this outline";
  return "the re-verified best Q " + json(best.quality.q).dump() + " is below " +
         json(kSimilarMinQRatio).dump() + " x the cached best Q " + json(seed.best_q).dump();
}

}  // namespace

ShapeKey shape_key(const PreparedPlan& plan) {
  ShapeKey key;
  key.group = similar_group(plan);
  key.signature = shape_signature(plan.canonical.contour);
  const double area = key.signature.area_mm2;
  key.bucket = area > 0 ? static_cast<int>(std::floor(bucket_position(area))) : 0;
  return key;
}

std::array<int, 2> lookup_buckets(const ShapeKey& key) {
  const double area = key.signature.area_mm2;
  if (!(area > 0)) return {key.bucket, key.bucket};
  const double at = bucket_position(area) - key.bucket;  // in [0, 1)
  return {key.bucket, at < 0.5 ? key.bucket - 1 : key.bucket + 1};
}

std::string index_name(const std::string& group, int bucket) {
  return "similar:" + group + ":" + std::to_string(bucket);
}

std::string signature_text(const ShapeSignature& s) {
  json out = json::array({s.area_mm2});
  for (double v : s.spectrum) out.push_back(v);
  return out.dump();
}

std::optional<ShapeSignature> parse_signature(std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (!j.is_array() || j.size() != kSignatureHarmonics + 1) return std::nullopt;
  for (const json& v : j) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return std::nullopt;
  }
  ShapeSignature s;
  s.area_mm2 = j[0].get<double>();
  for (std::size_t k = 0; k < s.spectrum.size(); ++k) s.spectrum[k] = j[k + 1].get<double>();
  return s;
}

std::optional<SimilarSeed> similar_seed(const json& result) {
  const json* object = member(result, "object");
  const json* polygon = object != nullptr ? member(*object, "polygon") : nullptr;
  const json* best = member(result, "best");
  const json* hash = member(result, "contour_hash");
  if (polygon == nullptr || best == nullptr || hash == nullptr || !hash->is_string())
    return std::nullopt;
  auto contour = polygon_from_json(*polygon);
  if (!contour || contour->size() < 3) return std::nullopt;
  SimilarSeed seed;
  seed.contour_hash = hash->get<std::string>();
  seed.contour = std::move(*contour);
  const auto first = pose_of(*best);
  if (!first) return std::nullopt;
  seed.poses.push_back(*first);
  seed.best_q = number_or(member(*best, "q"), 0.0);
  const json* feasible = member(*best, "feasible");
  const json* enveloping = member(*best, "enveloping");
  seed.best_feasible = feasible != nullptr && feasible->is_boolean() && feasible->get<bool>();
  seed.best_enveloping =
      enveloping != nullptr && enveloping->is_boolean() && enveloping->get<bool>();
  if (const json* alts = member(result, "alternatives"); alts != nullptr && alts->is_array()) {
    for (const json& g : *alts) {
      if (auto p = pose_of(g)) seed.poses.push_back(*p);
    }
  }
  return seed;
}

bool similar_allowed(const PreparedPlan& plan) {
  return plan.similar && plan.obstacles.empty();
}

bool same_part(const ShapeAlignment& a) {
  return a.rms_mm <= kSimilarRmsMm && a.max_mm <= kSimilarMaxMm;
}

ApiResult<SimilarVerdict> verify_similar(const PreparedPlan& plan, const SimilarSeed& seed,
                                         const ShapeAlignment& alignment, const Executor& exec) {
  const auto t0 = Clock::now();
  SimilarVerdict verdict;
  if (seed.poses.empty() || !seed.best_feasible) {
    verdict.reason = "the cached result has no feasible grasp to carry over";
    return verdict;
  }
  auto planner =
      Planner::create(plan.canonical.contour, similar_params(plan.params), plan.obstacles);
  if (!planner) return problem_from_error(planner.error(), "/object/polygon");
  const auto verify_start = Clock::now();
  // The work as jobs that the workers share (SharedJobs), the cached best's first: its carry-over,
  // then Algorithm 1's runs for it when it holds neither as placed nor nudged (the carry-over
  // falls back on two of them) or falls short of the test as placed (then the long way is
  // likely: docs/method.md), then its short refinement and, when it still falls short before
  // that, the long way beside it. The other grasps' carry-overs fill the gaps. What is answered
  // is what the steps one after the other would answer; only the time differs.
  const HandPose moved_best = move_pose(seed.poses.front(), alignment.motion);
  const SearchParams& sp = plan.params.search;
  const bool refine = refines(plan.params);
  const RefineParams long_rp = long_refine(plan.params);
  std::vector<Grasp> grasps(seed.poses.size());
  Grasp placed_best;
  std::optional<Grasp> held_best;
  bool need_runs = false, best_holds = false, doubt = false;
  Runs runs;
  std::optional<Grasp> long_way;
  enum : std::size_t {
    kPlaced,
    kRerun,
    kAtApproach,
    kBelow,
    kAbove,
    kSettle,
    kShort,
    kLong,
    kOthers
  };
  SharedJobs jobs(kOthers + grasps.size() - 1);
  const auto ensure = [&](std::size_t j) { jobs.ensure(j); };
  jobs.set(kPlaced, [&] {
    held_best = as_placed(*planner, moved_best, seed.best_enveloping, placed_best);
    need_runs = !held_best || !good_enough(*held_best, seed);
  });
  jobs.set(kRerun, [&] {
    ensure(kPlaced);
    if (need_runs) runs.rerun = rerun(*planner, moved_best);
  });
  const auto generated = [&](std::size_t at, double d) {
    return [&, at, d] {
      ensure(kPlaced);
      if (need_runs) {
        runs.generated[at] =
            planner->evaluate(planner->generate(moved_best.palm_angle_deg + d).pose);
      }
    };
  };
  jobs.set(kAtApproach, generated(1, 0.0));
  jobs.set(kBelow, generated(0, -1.0));
  jobs.set(kAbove, generated(2, 1.0));
  jobs.set(kSettle, [&] {
    ensure(kPlaced);
    if (held_best) {
      grasps.front() = *held_best;
    } else {
      ensure(kRerun);
      ensure(kAtApproach);
      grasps.front() = settle_best(*planner, placed_best, runs, seed.best_enveloping);
    }
    // Held, the best comes first in the answer's order (answer_order); otherwise the order waits
    // for the others, after these jobs.
    best_holds = holds(grasps.front(), seed.best_enveloping);
    doubt = refine && best_holds && !good_enough(grasps.front(), seed);
  });
  jobs.set(kShort, [&] {
    ensure(kSettle);
    if (refine && best_holds) {
      grasps.front() = refined(*planner, grasps.front(), short_refine(plan.params));
    }
  });
  jobs.set(kLong, [&] {
    ensure(kSettle);
    if (!doubt) return;
    for (const std::size_t j : {kRerun, kAtApproach, kBelow, kAbove}) ensure(j);
    long_way = thorough(*planner, placed_best, runs, long_rp, refine);
  });
  for (std::size_t k = 1; k < grasps.size(); ++k) {
    jobs.set(kOthers + k - 1, [&, k] {
      grasps[k] =
          carry_over(*planner, move_pose(seed.poses[k], alignment.motion), seed.best_enveloping);
    });
  }
  // The first worker follows the best's chain; the second starts on the others.
  std::vector<std::size_t> lanes[2];
  lanes[0] = {kPlaced, kRerun, kAtApproach, kSettle, kLong, kBelow, kAbove, kShort};
  for (std::size_t k = 1; k < grasps.size(); ++k) lanes[1].push_back(kOthers + k - 1);
  for (const std::size_t j : {kBelow, kAbove, kShort, kLong, kPlaced, kRerun, kAtApproach, kSettle})
    lanes[1].push_back(j);
  for (std::size_t k = 1; k < grasps.size(); ++k) lanes[0].push_back(kOthers + k - 1);
  exec(2, [&](std::size_t lane) {
    for (const std::size_t j : lanes[lane]) jobs.ensure(j);
  });
  jobs.rethrow();
  if (refine && !best_holds) {
    // The best holds no way: the answer's first is another grasp, refined now.
    const std::size_t first = answer_order(grasps, seed.best_enveloping, sp).front();
    grasps[first] = refined(*planner, grasps[first], short_refine(plan.params));
  }
  SearchResult chosen = choose(grasps, seed.best_enveloping, sp);
  if (!good_enough(chosen.best, seed)) {
    // Short of the test: the cached best the long way.
    if (!need_runs) runs = run_all(*planner, moved_best, exec);
    if (!long_way) long_way = thorough(*planner, placed_best, runs, long_rp, refine);
    const std::vector<Grasp> both = {grasps.front(), *long_way};
    grasps.front() = both[choose_grasps(both, planner->params().search).front()];
    chosen = choose(grasps, seed.best_enveloping, sp);
  }
  const auto refined_count = std::count_if(grasps.begin(), grasps.end(),
                                           [](const Grasp& g) { return g.refinement.refined; });
  const double verify_ms = ms_since(verify_start);
  const Grasp& best = chosen.best;
  verdict.best_q = best.quality.q;
  if (!good_enough(best, seed)) {
    verdict.reason = why_not(best, seed);
    return verdict;
  }
  const ClosureFrame closure = closure_frame(plan.canonical.contour, plan.closure_mu);
  verdict.result = result_json(*planner, chosen, plan.contour_hash, {}, &closure);
  // The request's effective parameters (the group it was matched in), not the verification's
  // refinement settings.
  verdict.result["params"] = params_json(plan.params);
  verdict.result["similar"] = {
      {"source_hash", seed.contour_hash},
      {"rotation_deg", alignment.motion.rotation_deg},
      {"translation_mm", {alignment.motion.translation.x, alignment.motion.translation.y}},
      {"outline_rms_mm", alignment.rms_mm},
      {"outline_max_mm", alignment.max_mm},
      {"grasps", seed.poses.size()},
      {"reverified", json::array({"feasible", "enveloping", "q", "q_robust", "closure"})},
      {"refined", refined_count},
      {"source_best_q", seed.best_q},
      {"min_q_ratio", kSimilarMinQRatio}};
  verdict.result["timing_ms"] = timing_json({ms_since(t0), verify_ms});
  verdict.accepted = true;
  return verdict;
}

}  // namespace grasp::api
