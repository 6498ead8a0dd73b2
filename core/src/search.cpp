#include "grasp/core/search.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <string>

namespace grasp {

namespace {
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

int SearchParams::angle_count() const {
  return static_cast<int>(std::floor((to_deg - from_deg) / step_deg + 1e-9)) + 1;
}

Problem SearchParams::validate() const {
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
  return std::nullopt;
}

Executor serial_executor() {
  return [](std::size_t n, const std::function<void(std::size_t)>& body) {
    for (std::size_t k = 0; k < n; ++k) body(k);
  };
}

Problem PlanParams::validate() const {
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

Result<Planner> Planner::create(const Polygon& contour, const PlanParams& params) {
  if (auto p = params.validate()) return *p;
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
  pl.generator_ = std::make_shared<GraspGenerator>(*pl.image_, *pl.outline_, pl.info_.max_radius_mm,
                                                   params.hand, params.generator, params.quality);
  return pl;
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

Grasp Planner::evaluate(const HandPose& pose_caller) const {
  HandPose p = pose_caller;
  p.palm = p.palm - info_.centroid;
  return to_caller(generator_->evaluate(p));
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
/// thumb touch) before not, then higher Q. Strict weak order; ties keep the lower angle.
bool ranks_above(const Grasp& a, const Grasp& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.enveloping != b.enveloping) return a.enveloping;
  return a.quality.q > b.quality.q;
}

}  // namespace

Result<SearchResult> Planner::search(const Executor& exec, const StopPredicate& stop) const {
  const SearchParams& sp = params_.search;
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
    }
  });
  if (cancelled.load()) {
    return Error{ErrorCode::kCancelled, "search stopped before all approach angles were tried"};
  }
  SearchResult out;
  out.curve.reserve(n);
  for (const Grasp& g : all) {
    out.curve.push_back({g.approach_deg, g.quality.q, g.feasible, g.enveloping, g.iterations});
  }
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return ranks_above(all[a], all[b]); });
  const size_t best = order.front();
  out.best = to_caller(all[best]);
  std::vector<double> taken = {all[best].approach_deg};
  for (size_t k : order) {
    if (static_cast<int>(out.alternatives.size()) >= sp.alternatives) break;
    if (k == best || !all[k].feasible || all[k].quality.q <= 0) continue;
    if (all[best].enveloping && !all[k].enveloping) continue;
    const bool far = std::all_of(taken.begin(), taken.end(), [&](double a) {
      return angular_distance(a, all[k].approach_deg) >= sp.alternative_separation_deg;
    });
    if (!far) continue;
    taken.push_back(all[k].approach_deg);
    out.alternatives.push_back(to_caller(all[k]));
  }
  return out;
}

Result<SearchResult> plan_grasp(const Polygon& contour, const PlanParams& params,
                                const Executor& exec, const StopPredicate& stop) {
  auto planner = Planner::create(contour, params);
  if (!planner) return planner.error();
  return planner->search(exec, stop);
}

}  // namespace grasp
