#include "grasp/core/search.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <numeric>
#include <string>

#include "free_space_search.h"
#include "refine.h"

namespace grasp {

namespace {
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

const char* rank_name(Rank rank) {
  return rank == Rank::kQ ? "q" : "q_robust";
}

const char* search_mode_name(SearchMode mode) {
  return mode == SearchMode::kExhaustive ? "exhaustive" : "fast";
}

MaybeError RefineParams::validate() const {
  if (max_evaluations < 0 || max_evaluations > 100000) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.refine_evaluations must be within [0, 100000], got " +
                     std::to_string(max_evaluations)};
  }
  if (!std::isfinite(step_mm) || step_mm <= 0 || step_mm > 10 || !std::isfinite(min_step_mm) ||
      min_step_mm <= 0 || min_step_mm > step_mm) {
    return Error{ErrorCode::kInvalidArgument,
                 "refinement steps need 0 < min_step_mm <= step_mm <= 10 mm"};
  }
  if (random_directions < 0 || random_directions > 64 || max_grasps < 1 || max_grasps > 64) {
    return Error{ErrorCode::kInvalidArgument,
                 "refinement needs random_directions within [0, 64] and max_grasps within [1, 64]"};
  }
  if (!std::isfinite(max_gain) || max_gain < 0 || max_gain > 10) {
    return Error{ErrorCode::kInvalidArgument, "refinement max_gain must be within [0, 10]"};
  }
  return std::nullopt;
}

MaybeError FreeSpaceParams::validate() const {
  if (!std::isfinite(below_q) || below_q < 0 || below_q > 1 || samples < 0 || samples > 100000 ||
      refine_grasps < 0 || refine_grasps > 64) {
    return Error{ErrorCode::kInvalidArgument,
                 "the free-space search needs below_q within [0, 1], samples within [0, 100000] "
                 "and refine_grasps within [0, 64]"};
  }
  return std::nullopt;
}

int SearchParams::angle_count() const {
  return static_cast<int>(std::floor((to_deg - from_deg) / step_deg + 1e-9)) + 1;
}

MaybeError SearchParams::validate() const {
  if (!std::isfinite(from_deg) || !std::isfinite(to_deg) || !std::isfinite(step_deg)) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.from_deg, to_deg and step_deg must be finite numbers"};
  }
  if (!(step_deg > 0)) {
    return Error{ErrorCode::kInvalidArgument, "search.step_deg must be > 0, got " + num(step_deg)};
  }
  if (from_deg > to_deg) {
    return Error{ErrorCode::kInvalidArgument, "search.from_deg (" + num(from_deg) +
                                                  ") must not exceed search.to_deg (" +
                                                  num(to_deg) + ")"};
  }
  if (to_deg - from_deg > 360.0 || std::abs(from_deg) > 3600.0) {
    return Error{ErrorCode::kInvalidArgument,
                 "search range must span at most 360 degrees within [-3600, 3600]"};
  }
  if (angle_count() > max_angles) {
    return Error{ErrorCode::kInvalidArgument, "search would try " + std::to_string(angle_count()) +
                                                  " approach angles; the limit is " +
                                                  std::to_string(max_angles) +
                                                  ": raise step_deg or narrow the range"};
  }
  if (alternatives < 0 || alternatives > max_alternatives) {
    return Error{ErrorCode::kInvalidArgument, "alternatives must be within [0, " +
                                                  std::to_string(max_alternatives) + "], got " +
                                                  std::to_string(alternatives)};
  }
  if (warm_chunk < 1 || warm_chunk > max_angles) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.warm_chunk must be within [1, " + std::to_string(max_angles) + "]"};
  }
  if (!std::isfinite(warm_gain_floor) || warm_gain_floor <= 0 || warm_gain_floor > 1) {
    return Error{ErrorCode::kInvalidArgument, "search.warm_gain_floor must be within (0, 1]"};
  }
  if (!std::isfinite(alternative_separation_deg) || alternative_separation_deg < 0 ||
      alternative_separation_deg > 180) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.alternative_separation_deg must be within [0, 180]"};
  }
  if (!std::isfinite(robust_window_deg) || robust_window_deg < 0 || robust_window_deg > 180) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.robust_window_deg must be within [0, 180] degrees (0: no neighbouring "
                 "approaches in q_robust), got " +
                     num(robust_window_deg)};
  }
  if (!std::isfinite(robust_offset_mm) || robust_offset_mm < 0 || robust_offset_mm > 5) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.robust_offset_mm must be within [0, 5] mm (0: no palm offsets in "
                 "q_robust), got " +
                     num(robust_offset_mm)};
  }
  if (robust_replans < 0 || robust_replans > 16 || robust_replan_candidates < 0 ||
      robust_replan_candidates > 360) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.robust_replans must be within [0, 16] and "
                 "search.robust_replan_candidates within [0, 360]"};
  }
  if (!std::isfinite(robust_replan_turn_deg) || robust_replan_turn_deg < 0 ||
      robust_replan_turn_deg > 10) {
    return Error{ErrorCode::kInvalidArgument,
                 "search.robust_replan_turn_deg must be within [0, 10] degrees, got " +
                     num(robust_replan_turn_deg)};
  }
  if (!std::isfinite(coarse_step_deg) || coarse_step_deg < 0 || coarse_step_deg > 90) {
    return Error{
        ErrorCode::kInvalidArgument,
        "search.coarse_step_deg must be within [0, 90] degrees, got " + num(coarse_step_deg)};
  }
  if (auto p = refine.validate()) return p;
  if (auto p = free_space.validate()) return p;
  return std::nullopt;
}

Executor serial_executor() {
  return [](std::size_t n, const std::function<void(std::size_t)>& body) {
    for (std::size_t k = 0; k < n; ++k) body(k);
  };
}

MaybeError PlanParams::validate() const {
  if (auto p = hand.validate()) return p;
  if (auto p = quality.validate()) return p;
  if (auto p = raster.validate()) return p;
  if (auto p = generator.validate()) return p;
  if (auto p = search.validate()) return p;
  if (2.0 * quality.contact_depth_mm > hand.strip_mm) {
    return Error{ErrorCode::kInvalidArgument,
                 "quality.contact_depth_mm (" + num(quality.contact_depth_mm) +
                     ") must be at most half the strip depth hand.strip_mm (" + num(hand.strip_mm) +
                     "): a link presses fully at twice the contact depth"};
  }
  if (raster.resolution_mm > hand.strip_mm) {
    return Error{ErrorCode::kInvalidArgument,
                 "resolution_mm (" + num(raster.resolution_mm) +
                     ") must not exceed the strip depth hand.strip_mm (" + num(hand.strip_mm) +
                     "): a strip must be at least one pixel deep"};
  }
  return std::nullopt;
}

std::vector<std::size_t> obstacles_near(const Polygon& contour, const PlanParams& params,
                                        const std::vector<Polygon>& obstacles) {
  std::vector<std::size_t> out;
  auto cleaned = clean_polygon(contour);
  if (!cleaned || obstacles.empty()) return out;
  const Vec2 c = area_centroid(cleaned.value());
  const double reach = hand_reach_mm(params.hand, params.generator, max_radius(cleaned.value(), c),
                                     params.raster.resolution_mm);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    if (polygon_meets_disc(obstacles[k], c, reach)) out.push_back(k);
  }
  return out;
}

namespace {

/// The obstacles moved into the object frame by to_object, and the raster of those near it.
Result<std::shared_ptr<Obstacles>> make_obstacles(const std::vector<Polygon>& cleaned,
                                                  const std::vector<std::size_t>& near,
                                                  const std::function<Vec2(Vec2)>& to_object,
                                                  double reach, const RasterParams& raster) {
  std::vector<Polygon> all;
  all.reserve(cleaned.size());
  for (const Polygon& poly : cleaned) {
    Polygon moved;
    moved.reserve(poly.size());
    for (const Vec2& v : poly) moved.push_back(to_object(v));
    all.push_back(std::move(moved));
  }
  std::vector<Polygon> close;
  close.reserve(near.size());
  for (std::size_t k : near) close.push_back(all[k]);
  auto img = rasterize_union(close, raster, Box{{-reach, -reach}, {reach, reach}});
  if (!img) {
    return Error{img.error().code, "the obstacles near the object: " + img.error().message};
  }
  auto out = std::make_shared<Obstacles>();
  out->polygons = ObstacleSet(std::move(all));
  out->image = std::move(img).value();
  return out;
}

/// Where replica p of the replans puts the object (docs/method.md): turned by ±turn_deg
/// (alternating) about its centroid and shifted by 0.35 of a pixel along both axes, in the four
/// diagonal directions in turn; the next four copies take half the turn and a half-pixel shift
/// along the axes, and so on, halving the turn every four.
struct ReplicaMotion {
  double turn_deg;
  Vec2 shift;
};
ReplicaMotion replica_motion(int p, double turn_deg, double resolution_mm) {
  const int ring = p / 4;
  const double turn = (p % 2 == 0 ? 1.0 : -1.0) * turn_deg / static_cast<double>(1 << ring);
  return {turn, (0.5 * resolution_mm) * unit_deg(45.0 * (ring + 1) + 90.0 * p)};
}

}  // namespace

Result<Planner> Planner::create(const Polygon& contour, const PlanParams& params,
                                const std::vector<Polygon>& obstacles) {
  if (auto p = params.validate()) return *p;
  std::vector<Polygon> clean_obstacles;
  clean_obstacles.reserve(obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    auto c = clean_polygon(obstacles[k]);
    if (!c) {
      return Error{ErrorCode::kInvalidArgument,
                   "obstacle " + std::to_string(k) + ": " + c.error().message};
    }
    clean_obstacles.push_back(std::move(c).value());
  }
  auto cleaned = clean_polygon(contour);
  if (!cleaned) return cleaned.error();
  const Polygon& poly = cleaned.value();
  Planner pl;
  pl.params_ = params;
  pl.info_.vertices = static_cast<int>(poly.size());
  pl.info_.area_mm2 = std::abs(signed_area(poly));
  pl.info_.centroid = area_centroid(poly);
  pl.info_.bbox = bounding_box(poly);
  pl.info_.max_radius_mm = max_radius(poly, pl.info_.centroid);
  const Box& b = pl.info_.bbox;
  const double extent = std::max(b.max.x - b.min.x, b.max.y - b.min.y);
  const double largest = params.hand.max_object_extent_mm();
  if (2.0 * pl.info_.max_radius_mm > largest) {
    return Error{
        ErrorCode::kObjectTooLarge,
        "object spans " + num(2.0 * pl.info_.max_radius_mm) +
            " mm across its centroid; this hand wraps objects up to " + num(largest) +
            " mm (palm plus both proximal links): scale the object down or enlarge the hand"};
  }
  if (extent < params.hand.min_object_extent_mm() || extent < 4.0 * params.raster.resolution_mm) {
    return Error{
        ErrorCode::kObjectTooSmall,
        "object is " + num(extent) + " mm across; the smallest this hand and resolution plan is " +
            num(std::max(params.hand.min_object_extent_mm(), 4.0 * params.raster.resolution_mm)) +
            " mm: check the units or use a finer resolution_mm"};
  }
  Polygon centred;
  centred.reserve(poly.size());
  for (const Vec2& p : poly) centred.push_back(p - pl.info_.centroid);
  auto img = rasterize(centred, params.raster);
  if (!img) return img.error();
  pl.image_ = std::make_shared<ObjectImage>(std::move(img).value());
  pl.outline_ = std::make_shared<Outline>(std::move(centred));
  if (!clean_obstacles.empty()) {
    const auto near = obstacles_near(poly, params, clean_obstacles);
    const double reach = hand_reach_mm(params.hand, params.generator, pl.info_.max_radius_mm,
                                       params.raster.resolution_mm);
    const Vec2 c = pl.info_.centroid;
    auto obs = make_obstacles(
        clean_obstacles, near, [c](Vec2 v) { return v - c; }, reach, params.raster);
    if (!obs) return obs.error();
    pl.obstacles_ = std::move(obs).value();
    for (std::size_t k : near) pl.near_.push_back(clean_obstacles[k]);
  }
  pl.generator_ = std::make_shared<GraspGenerator>(*pl.image_, *pl.outline_, pl.info_.max_radius_mm,
                                                   params.hand, params.generator, params.quality,
                                                   pl.obstacles_.get());
  pl.replicas_ = std::make_shared<Replicas>();
  return pl;
}

struct Planner::Replicas {
  std::once_flag once;
  std::vector<Replica> list;
};

const std::vector<Planner::Replica>& Planner::replicas() const {
  std::call_once(replicas_->once, [this] {
    const SearchParams& sp = params_.search;
    const double h = params_.raster.resolution_mm;
    const double reach = hand_reach_mm(params_.hand, params_.generator, info_.max_radius_mm, h);
    for (int p = 0; p < sp.robust_replans; ++p) {
      const ReplicaMotion m = replica_motion(p, sp.robust_replan_turn_deg, h);
      const Vec2 cs = unit_deg(m.turn_deg), c = info_.centroid;
      const auto to_object = [cs, m](Vec2 v) { return rotate(v, cs) + m.shift; };
      Polygon moved;
      moved.reserve(outline_->polygon().size());
      for (const Vec2& v : outline_->polygon()) moved.push_back(to_object(v));
      auto moved_img = rasterize(moved, params_.raster);
      if (!moved_img) continue;  // a copy that does not rasterise checks nothing
      Replica r;
      r.turn_deg = m.turn_deg;
      r.shift = m.shift;
      r.image = std::make_shared<ObjectImage>(std::move(moved_img).value());
      r.outline = std::make_shared<Outline>(std::move(moved));
      if (obstacles_) {  // the near ones, in the copy's frame (the far ones cannot touch the hand)
        std::vector<std::size_t> all(near_.size());
        std::iota(all.begin(), all.end(), std::size_t{0});
        auto obs = make_obstacles(
            near_, all, [&](Vec2 v) { return to_object(v - c); }, reach, params_.raster);
        if (!obs) continue;
        r.obstacles = std::move(obs).value();
      }
      r.generator =
          std::make_shared<GraspGenerator>(*r.image, *r.outline, info_.max_radius_mm, params_.hand,
                                           params_.generator, params_.quality, r.obstacles.get());
      replicas_->list.push_back(std::move(r));
    }
  });
  return replicas_->list;
}

Grasp Planner::to_caller(Grasp g) const {
  g.pose.palm = g.pose.palm + info_.centroid;
  for (auto& c : g.contacts) {
    if (c) c->center = c->center + info_.centroid;
  }
  return g;
}

Grasp Planner::generate(double approach_deg) const {
  return to_caller(generator_->run(approach_deg));
}

namespace {

/// What a neighbouring approach gives q_robust of grasp g: its Q, or 0 when it is infeasible or
/// does not envelop while g does.
double robust_term(const Grasp& g, const Grasp& other) {
  if (!other.feasible || (g.enveloping && !other.enveloping)) return 0;
  return other.quality.q;
}

/// Neighbours on each side that q_robust's window takes: those within window_deg (none when the
/// step is coarser: an approach 30° away says nothing about this one's neighbourhood).
size_t window_half(const SearchParams& sp, size_t n) {
  if (!(sp.robust_window_deg > 0) || n < 2) return 0;
  const auto half = static_cast<size_t>(std::floor(sp.robust_window_deg / sp.step_deg + 1e-9));
  return std::min(half, n - 1);
}

/// Calls f(j) for each neighbour j of approach k within q_robust's window (a sweep over the full
/// circle wraps around).
template <typename F>
void for_window(size_t k, size_t n, const SearchParams& sp, F&& f) {
  const size_t half = window_half(sp, n);
  const bool circular = std::abs(static_cast<double>(n) * sp.step_deg - 360.0) < 1e-6;
  for (size_t d = 1; d <= half; ++d) {
    for (const bool up : {false, true}) {
      if (!circular && (up ? k + d >= n : d > k)) continue;
      const size_t j = up ? (k + d) % n : (k + n - d % n) % n;
      if (j != k) f(j);
    }
  }
}

/// The part of each grasp's q_robust its neighbours on the curve give: the lowest of their robust
/// terms (their Q, not their q_robust) within the window; infinity without neighbours. ran, when
/// given, marks the approaches run (the others are no neighbours). Serial, in index order.
std::vector<double> window_caps(const std::vector<Grasp>& all, const SearchParams& sp,
                                const std::vector<char>* ran = nullptr) {
  const size_t n = all.size();
  std::vector<double> cap(n, detail::kNoCap);
  if (window_half(sp, n) == 0) return cap;
  for (size_t k = 0; k < n; ++k) {
    if (ran && !(*ran)[k]) continue;
    for_window(k, n, sp, [&](size_t j) {
      if (!ran || (*ran)[j]) cap[k] = std::min(cap[k], robust_term(all[k], all[j]));
    });
  }
  return cap;
}

}  // namespace

Grasp Planner::evaluate(const HandPose& pose_caller) const {
  HandPose p = pose_caller;
  p.palm = p.palm - info_.centroid;
  Grasp g = generator_->evaluate(p);
  g.q_robust = detail::offset_min(*generator_, g, params_.search.robust_offset_mm);
  return to_caller(g);
}

detail::RefineContext Planner::refine_context() const {
  return {*generator_, *outline_, params_,
          info_.max_radius_mm > 0 ? 1.0 / info_.max_radius_mm : 1.0};
}

Grasp Planner::refine(const Grasp& start_caller_frame, const StopPredicate& stop) const {
  return refine_with(refine_context(), start_caller_frame, stop);
}

Result<Grasp> Planner::refine(const Grasp& start_caller_frame, const RefineParams& rp,
                              const StopPredicate& stop) const {
  if (auto e = rp.validate()) return *e;
  PlanParams params = params_;
  params.search.refine = rp;
  detail::RefineContext ctx = refine_context();
  const detail::RefineContext with{ctx.generator, ctx.outline, params, ctx.torque_scale};
  return refine_with(with, start_caller_frame, stop);
}

Grasp Planner::refine_with(const detail::RefineContext& ctx, const Grasp& start_caller_frame,
                           const StopPredicate& stop) const {
  HandPose p = start_caller_frame.pose;
  p.palm = p.palm - info_.centroid;
  Grasp start = generator_->evaluate(p);
  start.q_robust = detail::offset_min(*generator_, start, params_.search.robust_offset_mm);
  start.approach_deg = start_caller_frame.approach_deg;
  start.converged = start_caller_frame.converged;
  start.iterations = start_caller_frame.iterations;
  start.gains = start_caller_frame.gains;
  start.from_replan = start_caller_frame.from_replan;
  start.from_free_space = start_caller_frame.from_free_space;
  return to_caller(detail::refine_grasp(ctx, start, detail::kNoCap, stop));
}

std::array<LinkFrame, kLinkCount> Planner::links(const Grasp& g) const {
  return place_links(params_.hand, g.pose);
}

namespace {

double angular_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

/// The ranking of grasps: feasible before infeasible, then enveloping (palm, index finger and
/// thumb touch) before not, then higher q_robust and higher Q (Rank::kQRobust) or higher Q alone
/// (Rank::kQ). Strict weak order; ties keep the lower angle.
bool ranks_above(const Grasp& a, const Grasp& b, Rank rank) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.enveloping != b.enveloping) return a.enveloping;
  if (rank == Rank::kQRobust && a.q_robust != b.q_robust) return a.q_robust > b.q_robust;
  return a.quality.q > b.quality.q;
}

double rank_score(const Grasp& g, Rank rank) {
  return rank == Rank::kQRobust ? g.q_robust : g.quality.q;
}

/// Indices of all, best first (ranks_above; ties keep the lower angle).
std::vector<size_t> ranked(const std::vector<Grasp>& all, Rank rank) {
  std::vector<size_t> order(all.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return ranks_above(all[a], all[b], rank); });
  return order;
}

/// The best grasp, then up to sp.alternatives others: feasible, Q > 0, enveloping when the best
/// is, each at least alternative_separation_deg from those taken before.
std::vector<size_t> choose(const std::vector<Grasp>& all, const SearchParams& sp) {
  const std::vector<size_t> order = ranked(all, sp.rank);
  const size_t best = order.front();
  std::vector<size_t> out = {best};
  for (size_t k : order) {
    if (static_cast<int>(out.size()) > sp.alternatives) break;
    if (k == best || !all[k].feasible || all[k].quality.q <= 0) continue;
    if (all[best].enveloping && !all[k].enveloping) continue;
    const bool far = std::all_of(out.begin(), out.end(), [&](size_t a) {
      return angular_distance(all[a].approach_deg, all[k].approach_deg) >=
             sp.alternative_separation_deg;
    });
    if (far) out.push_back(k);
  }
  return out;
}

/// Fast mode's first pass: every this many approaches of the grid.
size_t coarse_stride(const SearchParams& sp) {
  return static_cast<size_t>(std::max(1.0, std::round(sp.coarse_step_deg / sp.step_deg)));
}

/// Fast mode: the approaches not yet run in the windows of the grasps the ranking may still
/// choose or check (the best run, the top `need` feasible ones, the top `need` feasible enveloping
/// ones: the replans' and the refinement's candidates, and those choose() takes), ascending.
std::vector<size_t> missing_neighbours(const std::vector<Grasp>& all, const std::vector<char>& ran,
                                       const SearchParams& sp, size_t need) {
  const size_t n = all.size();
  std::vector<char> want(n, 0);
  size_t feasible = 0, wrapping = 0;
  bool first = true;
  for (size_t k : ranked(all, sp.rank)) {
    if (!ran[k]) continue;
    if (first) want[k] = 1, first = false;
    if (!all[k].feasible || (feasible >= need && wrapping >= need)) break;
    if (feasible++ < need) want[k] = 1;
    if (all[k].enveloping && wrapping++ < need) want[k] = 1;
  }
  for (size_t k : choose(all, sp)) want[k] = ran[k];
  std::vector<char> missing(n, 0);
  for (size_t k = 0; k < n; ++k) {
    if (want[k]) for_window(k, n, sp, [&](size_t j) { missing[j] = !ran[j]; });
  }
  std::vector<size_t> out;
  for (size_t k = 0; k < n; ++k) {
    if (missing[k]) out.push_back(k);
  }
  return out;
}

/// Fast mode's last resort: every approach not yet run when the best run scores q_robust 0 (or
/// less), where the ranking falls to Q alone, whose narrow peaks the coarse pass can miss; else
/// none.
std::vector<size_t> rest_when_flat(const std::vector<Grasp>& all, const std::vector<char>& ran,
                                   Rank rank) {
  std::vector<size_t> out;
  for (size_t k : ranked(all, rank)) {
    if (!ran[k]) continue;
    if (all[k].q_robust > 0) return out;
    break;
  }
  for (size_t k = 0; k < all.size(); ++k) {
    if (!ran[k]) out.push_back(k);
  }
  return out;
}

/// Whether every neighbour in approach k's window has run.
bool window_complete(size_t k, const std::vector<char>& ran, const SearchParams& sp) {
  bool complete = true;
  for_window(k, ran.size(), sp, [&](size_t j) { complete = complete && ran[j]; });
  return complete;
}

}  // namespace

bool Planner::run_approaches(const std::vector<size_t>& which, std::vector<Grasp>& all,
                             std::vector<double>& offset, std::vector<char>& ran,
                             const Executor& exec, const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  std::atomic<bool> cancelled{false};
  exec(which.size(), [&](size_t i) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    if (stop && stop()) {
      cancelled.store(true);
      return;
    }
    const size_t k = which[i];
    all[k] = generator_->run(sp.angle(static_cast<int>(k)));
    offset[k] = detail::offset_min(*generator_, all[k], sp.robust_offset_mm);
    all[k].q_robust = offset[k];
  });
  if (cancelled.load()) return false;
  for (size_t k : which) ran[k] = 1;
  return true;
}

Result<SearchResult> Planner::search_fast(const Executor& exec, const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  const auto n = static_cast<size_t>(sp.angle_count());
  const size_t need = static_cast<size_t>(std::max(sp.refine.max_grasps, sp.alternatives + 1));
  std::vector<Grasp> all(n), sweep(n);  // sweep: each approach's run (replans may replace all[k])
  std::vector<double> offset(n, 0.0), sweep_offset(n, 0.0), replan_cap(n, detail::kNoCap);
  std::vector<char> ran(n, 0), checked(n, 0);
  std::vector<size_t> which;
  for (size_t k = 0; k < n; k += coarse_stride(sp)) which.push_back(k);
  while (!which.empty()) {
    if (!run_approaches(which, all, offset, ran, exec, stop)) {
      return Error{ErrorCode::kCancelled, "search stopped before all approach angles were tried"};
    }
    for (size_t k : which) sweep[k] = all[k], sweep_offset[k] = offset[k];
    const std::vector<double> window = window_caps(all, sp, &ran);
    for (size_t k = 0; k < n; ++k) {
      all[k].q_robust = std::min({offset[k], window[k], replan_cap[k]});
    }
    which = missing_neighbours(all, ran, sp, need);
    if (!which.empty()) continue;
    if (!check_replans(all, offset, replan_cap, checked, &ran, exec, stop)) {
      return Error{ErrorCode::kCancelled, "search stopped while replanning the chosen approaches"};
    }
    which = missing_neighbours(all, ran, sp, need);
    if (which.empty()) which = rest_when_flat(all, ran, sp.rank);
  }
  SearchResult out;
  const std::vector<double> sweep_window = window_caps(sweep, sp, &ran);
  const std::vector<double> window = window_caps(all, sp, &ran);
  std::vector<Grasp> kept;  // the approaches whose window ran whole: those a fast search chooses
  std::vector<double> cap;
  for (size_t k = 0; k < n; ++k) {
    if (!ran[k]) continue;
    const Grasp& g = sweep[k];
    out.curve.push_back({g.approach_deg, g.quality.q,
                         std::min({sweep_offset[k], sweep_window[k], replan_cap[k]}), g.feasible,
                         g.enveloping, g.iterations});
    if (!window_complete(k, ran, sp)) continue;
    cap.push_back(std::min(window[k], replan_cap[k]));
    kept.push_back(all[k]);
    kept.back().q_robust = std::min(offset[k], cap.back());
  }
  if (sp.refine.enabled && !refine_chosen(kept, cap, exec, stop)) {
    return Error{ErrorCode::kCancelled, "search stopped while refining the chosen grasps"};
  }
  std::vector<size_t> chosen = choose(kept, sp);
  if (!add_free_space(kept, chosen, out, exec, stop)) {
    return Error{ErrorCode::kCancelled, "search stopped in the free-space search"};
  }
  out.best = to_caller(kept[chosen.front()]);
  for (size_t k = 1; k < chosen.size(); ++k) out.alternatives.push_back(to_caller(kept[chosen[k]]));
  return out;
}

bool Planner::add_free_space(std::vector<Grasp>& grasps, std::vector<size_t>& chosen,
                             SearchResult& out, const Executor& exec,
                             const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  const Grasp& top = grasps[chosen.front()];
  if (!sp.free_space.enabled || near_.empty() ||
      (top.feasible && top.enveloping && top.quality.q >= sp.free_space.below_q)) {
    return true;
  }
  // No good enveloping grasp between the obstacles: the free-space search (docs/method.md).
  detail::FreeSpaceOutcome fs = detail::free_space_search(refine_context(), exec, stop);
  if (fs.cancelled) return false;
  out.free_space = fs.report;
  grasps.insert(grasps.end(), fs.grasps.begin(), fs.grasps.end());
  chosen = choose(grasps, sp);
  return true;
}

Result<SearchResult> Planner::search(const Executor& exec, const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  if (sp.mode == SearchMode::kFast && sp.rank == Rank::kQRobust && !sp.warm_start &&
      coarse_stride(sp) > 1) {
    return search_fast(exec, stop);
  }
  const auto n = static_cast<size_t>(sp.angle_count());
  std::vector<Grasp> all(n);
  std::atomic<bool> cancelled{false};
  const size_t chunk = sp.warm_start ? static_cast<size_t>(sp.warm_chunk) : 1;
  const size_t chunks = (n + chunk - 1) / chunk;
  exec(chunks, [&](size_t c) {
    for (size_t k = c * chunk; k < std::min(n, (c + 1) * chunk); ++k) {
      if (cancelled.load(std::memory_order_relaxed)) return;
      if (stop && stop()) {
        cancelled.store(true);
        return;
      }
      const double angle = sp.angle(static_cast<int>(k));
      if (k == c * chunk) {
        all[k] = generator_->run(angle);
      } else {
        HandPose start = all[k - 1].pose;  // the neighbour's grasp, turned about the centroid
        start.palm = rotate(start.palm, unit_deg(angle - all[k - 1].approach_deg));
        start.palm_angle_deg = angle;
        std::array<double, kLinkCount + 1> gains = all[k - 1].gains;
        for (double& g : gains) g = std::max(g, sp.warm_gain_floor);
        all[k] = generator_->run_from(start, gains);
      }
      all[k].q_robust = detail::offset_min(*generator_, all[k], sp.robust_offset_mm);
    }
  });
  if (cancelled.load()) {
    return Error{ErrorCode::kCancelled, "search stopped before all approach angles were tried"};
  }
  std::vector<double> offset(n);  // each grasp's own robust score: the palm offsets
  for (size_t k = 0; k < n; ++k) offset[k] = all[k].q_robust;
  std::vector<double> cap = window_caps(all, sp);
  // The curve is the sweep's (Algorithm 2 from the open hand), with the robust score its grasps
  // get from the offsets, the window and the replans.
  SearchResult out;
  out.curve.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const Grasp& g = all[k];
    all[k].q_robust = std::min(offset[k], cap[k]);
    out.curve.push_back(
        {g.approach_deg, g.quality.q, g.q_robust, g.feasible, g.enveloping, g.iterations});
  }
  std::vector<double> replan_cap(n, detail::kNoCap);
  std::vector<char> checked(n, 0);
  if (!check_replans(all, offset, replan_cap, checked, nullptr, exec, stop)) {
    return Error{ErrorCode::kCancelled, "search stopped while replanning the chosen approaches"};
  }
  const std::vector<double> window = window_caps(all, sp);  // a better start changes a Q
  for (size_t k = 0; k < n; ++k) {
    out.curve[k].q_robust = std::min(out.curve[k].q_robust, replan_cap[k]);
    cap[k] = std::min(window[k], replan_cap[k]);
    all[k].q_robust = std::min(offset[k], cap[k]);
  }
  if (sp.refine.enabled && !refine_chosen(all, cap, exec, stop)) {
    return Error{ErrorCode::kCancelled, "search stopped while refining the chosen grasps"};
  }
  std::vector<size_t> chosen = choose(all, sp);
  if (!add_free_space(all, chosen, out, exec, stop)) {
    return Error{ErrorCode::kCancelled, "search stopped in the free-space search"};
  }
  out.best = to_caller(all[chosen.front()]);
  for (size_t k = 1; k < chosen.size(); ++k) out.alternatives.push_back(to_caller(all[chosen[k]]));
  return out;
}

bool Planner::check_replans(std::vector<Grasp>& all, std::vector<double>& offset,
                            std::vector<double>& replan_cap, std::vector<char>& checked,
                            const std::vector<char>* ran, const Executor& exec,
                            const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  if (sp.robust_replans == 0 || sp.rank != Rank::kQRobust) return true;
  const std::vector<Replica>& replicas = this->replicas();
  const size_t reps = replicas.size();
  if (reps == 0) return true;
  const size_t need = static_cast<size_t>(std::max(sp.refine.max_grasps, sp.alternatives + 1));
  size_t used = static_cast<size_t>(std::count(checked.begin(), checked.end(), char{1}));
  std::atomic<bool> cancelled{false};
  const auto stopped = [&] {
    if (cancelled.load(std::memory_order_relaxed)) return true;
    if (stop && stop()) cancelled.store(true);
    return cancelled.load(std::memory_order_relaxed);
  };
  // Whether c is a better grasp than g at the same approach: enveloping first, then its own
  // robust score (the palm offsets), then Q.
  const auto better = [](const Grasp& c, double c_offset, const Grasp& g, double g_offset) {
    if (!c.feasible) return false;
    if (c.enveloping != g.enveloping || !g.feasible) return c.enveloping || !g.feasible;
    if (c_offset != g_offset) return c_offset > g_offset;
    return c.quality.q > g.quality.q;
  };
  while (used < static_cast<size_t>(sp.robust_replan_candidates)) {
    // The unchecked ones among the top `need` feasible grasps of the ranking as it stands.
    std::vector<size_t> batch;
    size_t seen = 0;
    for (size_t k : ranked(all, sp.rank)) {
      if (seen >= need || !all[k].feasible) break;
      ++seen;
      if (!checked[k]) batch.push_back(k);
    }
    batch.resize(std::min(batch.size(), static_cast<size_t>(sp.robust_replan_candidates) - used));
    if (batch.empty()) break;
    // 1. The replans: Algorithm 1 from the open hand on each copy.
    std::vector<Grasp> replan(batch.size() * reps);
    exec(replan.size(), [&](size_t t) {
      if (stopped()) return;
      const Replica& r = replicas[t % reps];
      replan[t] = r.generator->run(all[batch[t / reps]].approach_deg + r.turn_deg);
    });
    if (cancelled.load()) return false;
    // 2. A replan that ends on a better grasp than this object's own run is a start worth
    // settling from here: its pose, moved back into this object's frame, is run again by
    // Algorithm 1 on this outline (docs/method.md, "A replan's better grasp as a start").
    std::vector<Grasp> settled(replan.size());
    std::vector<double> settled_offset(replan.size(), 0.0);
    exec(replan.size(), [&](size_t t) {
      if (stopped()) return;
      const Grasp& g = all[batch[t / reps]];
      const Grasp& rg = replan[t];
      if (!rg.feasible || !(rg.enveloping || !g.enveloping) ||
          (rg.enveloping == g.enveloping && rg.quality.q <= g.quality.q)) {
        return;
      }
      const Replica& r = replicas[t % reps];
      HandPose start = rg.pose;
      start.palm = rotate(start.palm - r.shift, unit_deg(-r.turn_deg));
      start.palm_angle_deg = g.approach_deg;
      settled[t] = generator_->run_from(start);
      settled[t].approach_deg = g.approach_deg;
      settled[t].from_replan = true;
      settled_offset[t] = detail::offset_min(*generator_, settled[t], sp.robust_offset_mm);
    });
    if (cancelled.load()) return false;
    for (size_t i = 0; i < batch.size(); ++i) {
      const size_t k = batch[i];
      for (size_t p = 0; p < reps; ++p) {
        const size_t t = i * reps + p;
        if (better(settled[t], settled_offset[t], all[k], offset[k])) {
          all[k] = settled[t];
          offset[k] = settled_offset[t];
        }
      }
      for (size_t p = 0; p < reps; ++p) {
        replan_cap[k] = std::min(replan_cap[k], robust_term(all[k], replan[i * reps + p]));
      }
      checked[k] = 1;
    }
    used += batch.size();
    const std::vector<double> window = window_caps(all, sp, ran);
    for (size_t k = 0; k < all.size(); ++k) {
      all[k].q_robust = std::min({offset[k], window[k], replan_cap[k]});
    }
  }
  return true;
}

bool Planner::refine_chosen(std::vector<Grasp>& all, const std::vector<double>& cap,
                            const Executor& exec, const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
  std::atomic<bool> cancelled{false};
  const StopPredicate latched = [&] {
    if (!cancelled.load(std::memory_order_relaxed) && stop && stop()) cancelled.store(true);
    return cancelled.load(std::memory_order_relaxed);
  };
  const detail::RefineContext ctx = refine_context();
  std::vector<char> done(all.size(), 0);
  auto refine_all = [&](const std::vector<size_t>& which) {
    exec(which.size(), [&](size_t i) {
      const size_t k = which[i];
      if (latched()) return;
      all[k] = detail::refine_grasp(ctx, all[k], cap[k], latched);
    });
    for (size_t k : which) done[k] = 1;
  };
  // First the grasps the generator's values would choose, then any that could still overtake the
  // lowest of them: a score within max_gain of it.
  std::vector<size_t> first;
  for (size_t k : choose(all, sp)) {
    if (all[k].feasible && all[k].enveloping) first.push_back(k);
  }
  first.resize(std::min(first.size(), static_cast<size_t>(sp.refine.max_grasps)));
  refine_all(first);
  if (cancelled.load()) return false;
  double bar = -1;
  if (first.size() == static_cast<size_t>(sp.alternatives) + 1) {
    bar = rank_score(all[first.front()], sp.rank);
    for (size_t k : first) bar = std::min(bar, rank_score(all[k], sp.rank));
  }
  std::vector<size_t> more;
  for (size_t k : ranked(all, sp.rank)) {
    if (first.size() + more.size() >= static_cast<size_t>(sp.refine.max_grasps)) break;
    if (done[k] || !all[k].feasible || !all[k].enveloping) continue;
    if (rank_score(all[k], sp.rank) * (1.0 + sp.refine.max_gain) < bar) break;
    more.push_back(k);
  }
  refine_all(more);
  return !cancelled.load();
}

std::vector<std::size_t> choose_grasps(const std::vector<Grasp>& grasps, const SearchParams& sp) {
  if (grasps.empty()) return {};
  return choose(grasps, sp);
}

Result<SearchResult> plan_grasp(const Polygon& contour, const PlanParams& params,
                                const Executor& exec, const StopPredicate& stop,
                                const std::vector<Polygon>& obstacles) {
  auto planner = Planner::create(contour, params, obstacles);
  if (!planner) return planner.error();
  return planner->search(exec, stop);
}

}  // namespace grasp
