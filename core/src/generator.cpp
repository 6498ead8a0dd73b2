#include "grasp/core/generator.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <mutex>
#include <numbers>
#include <string>
#include <vector>

#include "clearance.h"
#include "counters.h"

namespace grasp {

MaybeError GeneratorParams::validate() const {
  struct Field {
    const char* name;
    double value, lo, hi;
  };
  const Field fields[] = {
      {"alpha", alpha, 0, 1e3},
      {"beta", beta, 0, 1e4},
      {"lambda", lambda, 0, 1e3},
      {"mu", mu, 0, 1e4},
      {"gamma", gamma, 0, 1e3},
      {"max_step_fraction", max_step_fraction, 1e-3, 10},
      {"contact_step_fraction", contact_step_fraction, 1e-3, 10},
      {"approach_fraction", approach_fraction, 0, 10},
      {"free_speedup", free_speedup, 1, 100},
      {"stop_threshold", stop_threshold, 1e-9, 10},
      {"decay_rate", decay_rate, 0.5, 1},
      {"gain_recovery", gain_recovery, 1, 2},
      {"start_clearance_mm", start_clearance_mm, 0, 1e3},
      {"advance_max_steps", advance_max_steps, 1, 1e4},
      {"fit_clearance_mm", fit_clearance_mm, 0, 20},
  };
  for (const Field& f : fields) {
    if (!std::isfinite(f.value) || f.value < f.lo || f.value > f.hi) {
      return Error{ErrorCode::kInvalidArgument,
                   std::string("generator.") + f.name + " must be within [" + std::to_string(f.lo) +
                       ", " + std::to_string(f.hi) + "], got " + std::to_string(f.value)};
    }
  }
  if (beta <= alpha || mu <= lambda) {
    return Error{ErrorCode::kInvalidArgument,
                 "generator gains need alpha < beta and lambda < mu (outward forces must win, "
                 "eqs 10-12)"};
  }
  if (max_iterations < 1 || max_iterations > 100000 || min_iterations < 0 ||
      min_iterations > max_iterations || decay_after < 0 || feasibility_iterations < 0 ||
      advance_rounds < 0 || advance_rounds > 64 || feasibility_iterations > 100000) {
    return Error{ErrorCode::kInvalidArgument,
                 "generator iteration counts must satisfy 0 <= min_iterations <= max_iterations "
                 "<= 100000, decay_after >= 0, 0 <= feasibility_iterations <= 100000 and "
                 "0 <= advance_rounds <= 64"};
  }
  return std::nullopt;
}

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

/// F(A_n) and F(B_n) of eq. (9), in pixels of force per pixel of link length.
struct Forces {
  std::array<double, kLinkCount> inner{}, outer{};
  bool outer_clear = true;  ///< no object in any B_n
  /// Object in some A_n or B_n of the palm, the index finger, the thumb.
  bool palm_touching = false, index_touching = false, thumb_touching = false;
};

Forces forces_from(const Histogram& h, const HandModel& hand, double res) {
  Forces f;
  for (int n = 0; n < kLinkCount; ++n) {
    const double length_px = hand.length(n) / res;
    const auto k = static_cast<size_t>(n);
    // H(L(A_n)): the strip's pixels off the object. The strip's pixel count is taken as its
    // area in pixels (L_n h / res^2) rather than its lattice count, which jitters with the
    // strip's angle by up to a perimeter of pixels (docs/method.md, deviations).
    const double strip_px = length_px * (hand.strip_mm / res);
    const double on_object =
        static_cast<double>(h[static_cast<size_t>(label_inner(n) + 1)]) / kFull;
    f.inner[k] = std::max(0.0, strip_px - on_object) / length_px;
    const int64_t outer_hits = h[static_cast<size_t>(label_outer(n) + 1)];
    f.outer[k] = static_cast<double>(outer_hits) / kFull / length_px;
    if (outer_hits != 0) f.outer_clear = false;
    if (outer_hits != 0 || h[static_cast<size_t>(label_inner(n) + 1)] != 0) {
      (n == kPalm ? f.palm_touching : n < kPalm ? f.index_touching : f.thumb_touching) = true;
    }
  }
  return f;
}

/// Obstacle pixels in either strip of a link (ho: the obstacle raster's H) push it out like
/// object pixels in its B_n; they move the step control's touching flags but never count as
/// contact.
void add_obstacle_forces(const Histogram& ho, const HandModel& hand, double res, Forces& f) {
  for (int n = 0; n < kLinkCount; ++n) {
    const int64_t hits =
        ho[static_cast<size_t>(label_inner(n) + 1)] + ho[static_cast<size_t>(label_outer(n) + 1)];
    if (hits == 0) continue;
    f.outer[static_cast<size_t>(n)] += static_cast<double>(hits) / kFull / (hand.length(n) / res);
    f.outer_clear = false;
    (n == kPalm ? f.palm_touching : n < kPalm ? f.index_touching : f.thumb_touching) = true;
  }
}

/// One iteration's changes: Δθ by joint (deg) and the palm translation (mm).
struct Step {
  std::array<double, kLinkCount> joint{};
  Vec2 palm;
  double size() const {
    double s = std::abs(palm.x) + std::abs(palm.y);
    for (int n : kJoints) s += std::abs(joint[static_cast<size_t>(n)]);
    return s;
  }
};

/// Gains of the adaptive step control: per joint and for the palm, in (0, 1].
struct Gains {
  std::array<double, kLinkCount> joint = {1, 1, 1, 1, 1, 1};
  double palm = 1;
};

/// Eqs (10)-(11) along one finger, distal joint first: what a joint cannot absorb within its
/// limits passes (desired minus achieved) to the next joint toward the palm. Returns the residual
/// left at the palm joint.
double finger_step(const std::array<int, 3>& chain, int count, const Forces& f,
                   const HandModel& hand, const HandPose& pose, const Gains& g, double alpha,
                   double beta, double min_push, Step& step) {
  double residual = 0;
  for (int k = 0; k < count; ++k) {
    const auto n = static_cast<size_t>(chain[static_cast<size_t>(k)]);
    double own = alpha * f.inner[n] - beta * f.outer[n];
    if (f.outer[n] > 0 && own > -min_push) own = -min_push;
    const double desired = g.joint[n] * own + residual;
    const double target =
        std::clamp(pose.joint_deg[n] + desired, hand.joint_min_deg[n], hand.joint_max_deg[n]);
    step.joint[n] = target - pose.joint_deg[n];
    residual = desired - step.joint[n];
  }
  return residual;
}

/// Lower bound of the distance (mm) from a chain of links to the object: their long edges
/// sampled every 2 mm or less. Stops early once the bound is at or below `enough` (the caller
/// clamps it there anyway), so the answer is exact whenever it is above.
double chain_clearance(const ClearanceMap& map, const std::array<LinkFrame, kLinkCount>& links,
                       std::initializer_list<int> chain, double h, double enough) {
  double c = std::numeric_limits<double>::infinity();
  for (int n : chain) {
    const LinkFrame& f = links[static_cast<size_t>(n)];
    const int k = std::max(1, static_cast<int>(std::ceil(f.length_mm / 2.0)));
    const double spacing = f.length_mm / k;
    for (const double side : {h, -h}) {
      const Vec2 a = f.base + side * f.normal;
      for (int s = 0; s <= k; ++s) {
        c = std::min(c, map.at(a + (s * spacing) * f.dir) - 0.5 * spacing);
        if (c <= enough) return std::max(0.0, c);
      }
    }
  }
  return std::max(0.0, c);
}

/// Conservative advancement of a part that touches nothing (GeneratorParams::advance_rounds): the
/// largest multiple t of its step that keeps the chain's links at least margin from the object.
/// A finger's step is its joint steps s with the palm moved by palm_step; with palm_moves, the
/// step is the palm's translation palm_step (s then holds no joint steps). Each round moves the
/// part by its clearance less the margin at speed_bound, a bound of any of its points' travel per
/// unit t (Σ|Δθ| x reach, or |palm_step|), so no round can pass through the object; joints stop
/// at their limits. Returns t (0 when already within the margin).
double advance(const HandModel& hand, const GeneratorParams& p, const ClearanceMap& map,
               const HandPose& pose, Vec2 palm_step, const Step& s,
               std::initializer_list<int> chain, double speed_bound, double margin,
               bool palm_moves) {
  const double h = hand.strip_mm;
  double t = 0;
  for (int round = 0; round < p.advance_rounds; ++round) {
    HandPose at = pose;
    at.palm = at.palm + (palm_moves ? t : 1.0) * palm_step;
    for (int n : chain) {
      const auto k = static_cast<size_t>(n);
      at.joint_deg[k] = std::clamp(pose.joint_deg[k] + t * s.joint[k], hand.joint_min_deg[k],
                                   hand.joint_max_deg[k]);
    }
    const double c = chain_clearance(map, place_links(hand, at), chain, h, margin);
    if (c <= margin) break;
    t = std::min(p.advance_max_steps, t + (c - margin) / speed_bound);
    if (t >= p.advance_max_steps) break;
  }
  return t;
}

/// Caps how far hand points travel in one iteration (first order, mm). Each part (palm, index
/// finger, thumb) may move a share of its clearance from the object, between the contact cap
/// and the free cap, and only the contact cap once it touches: links approach the object in
/// small steps and settle onto it instead of tunnelling, but close quickly while far from it.
/// The palm's move counts against each finger's allowance, since it carries the fingers.
void limit_travel(const HandModel& hand, const GeneratorParams& p, const Forces& f,
                  const ClearanceMap& map, const std::array<LinkFrame, kLinkCount>& links,
                  const HandPose& pose, Step& s) {
  const double h = hand.strip_mm;
  const double free_cap = p.max_step_fraction * h, touch_cap = p.contact_step_fraction * h;
  auto cap = [&](bool touching, std::initializer_list<int> chain) {
    if (touching) return touch_cap;
    // Below touch_cap / approach_fraction the cap is touch_cap whatever the exact clearance.
    const double enough = p.approach_fraction > 0 ? touch_cap / p.approach_fraction
                                                  : std::numeric_limits<double>::infinity();
    return std::clamp(p.approach_fraction * chain_clearance(map, links, chain, h, enough),
                      touch_cap, free_cap);
  };
  // The factor applied to a part's travel: down to its cap, or up to it (at most free_speedup)
  // while the part touches nothing.
  auto scale = [&](double travel, double room, bool touching) {
    if (travel <= 0) return 1.0;
    if (travel > room) return room / travel;
    return touching ? 1.0 : std::min(p.free_speedup, room / travel);
  };
  const double palm = norm(s.palm);
  double kp = scale(palm, cap(f.palm_touching, {kPalm}), f.palm_touching);
  if (p.advance_rounds > 0 && palm > 0 && !f.palm_touching && !f.index_touching &&
      !f.thumb_touching) {
    // Nothing touches: the whole hand translates with the palm, by conservative advancement.
    kp = std::max(kp, advance(hand, p, map, pose, s.palm, Step{}, {0, 1, 2, kPalm, 4, 5}, palm,
                              touch_cap, true));
  }
  s.palm = kp * s.palm;
  auto limit_finger = [&](std::initializer_list<int> chain, bool touching) {
    // Σ|Δθ| x reach bounds the travel of every point of the finger.
    double travel = 0;
    for (int n : chain)
      travel += std::abs(s.joint[static_cast<size_t>(n)]) * kDegToRad * joint_reach_mm(hand, n);
    const double room = std::max(0.0, cap(touching, chain) - kp * palm);
    double k = scale(travel, room, touching);
    if (!touching && p.advance_rounds > 0 && travel > 0) {
      k = std::max(k, advance(hand, p, map, pose, s.palm, s, chain, travel, touch_cap, false));
    }
    if (k != 1.0) {
      for (int n : chain) s.joint[static_cast<size_t>(n)] *= k;
    }
  };
  limit_finger({0, 1, 2}, f.index_touching);
  limit_finger({4, 5}, f.thumb_touching);
}

}  // namespace

struct GraspGenerator::LazyClearance {
  std::once_flag once;
  double margin_mm = 0;
  const ObjectImage* obstacles = nullptr;
  std::unique_ptr<const ClearanceMap> map;
};

GraspGenerator::GraspGenerator(const ObjectImage& object, const Outline& outline,
                               double object_radius_mm, const HandModel& hand,
                               const GeneratorParams& params, const QualityParams& quality,
                               const Obstacles* obstacles)
    : object_(object),
      outline_(outline),
      radius_(object_radius_mm),
      hand_(hand),
      params_(params),
      quality_(quality) {
  if (obstacles != nullptr && !obstacles->polygons.empty()) obstacles_ = obstacles;
  counter_ = make_counter(params_.implementation, object_, canvas_half_mm());
  const ObjectImage* near = nullptr;
  if (obstacles_ != nullptr && obstacles_->image.area_prefix.size() > 1 &&
      obstacles_->image.area_prefix.back() > 0) {
    near = &obstacles_->image;
    obstacle_counter_ = make_counter(params_.implementation, *near, canvas_half_mm());
  }
  // The map reaches as far as a clearance can still shrink a free part's cap.
  const double margin = params_.approach_fraction > 0
                            ? params_.max_step_fraction * hand_.strip_mm / params_.approach_fraction
                            : 0.0;
  clearance_ = std::make_shared<LazyClearance>();
  clearance_->margin_mm = std::max(4.0 * hand_.strip_mm, margin);
  clearance_->obstacles = near;
}

const ClearanceMap& GraspGenerator::clearance() const {
  LazyClearance& c = *clearance_;
  std::call_once(c.once, [&] {
    c.map = std::make_unique<const ClearanceMap>(object_, c.margin_mm, c.obstacles);
  });
  return *c.map;
}

double hand_reach_mm(const HandModel& hand, const GeneratorParams& params, double object_radius_mm,
                     double resolution_mm) {
  const double start = object_radius_mm + hand.strip_mm + params.start_clearance_mm;
  const double finger = std::max(hand.index_length_mm(), hand.thumb_length_mm());
  return start + 0.5 * hand.length(kPalm) + finger + 2 * hand.strip_mm + resolution_mm;
}

double GraspGenerator::start_distance_mm() const {
  return radius_ + hand_.strip_mm + params_.start_clearance_mm;
}

double GraspGenerator::canvas_half_mm() const {
  return hand_reach_mm(hand_, params_, radius_, object_.resolution_mm);
}

bool GraspGenerator::obstacle_overlaps(const LinkFrame& link) const {
  return obstacles_ != nullptr && obstacles_->polygons.overlaps(link);
}

bool GraspGenerator::feasible(const std::array<LinkFrame, kLinkCount>& links,
                              const Histogram& h) const {
  for (int n = 0; n < kLinkCount; ++n) {
    if (h[static_cast<size_t>(label_outer(n) + 1)] != 0) return false;
  }
  return clear_of_obstacles(links);
}

bool GraspGenerator::clear_of_obstacles(const std::array<LinkFrame, kLinkCount>& links) const {
  return std::none_of(links.begin(), links.end(),
                      [&](const LinkFrame& link) { return obstacle_overlaps(link); });
}

HandPose GraspGenerator::start_pose(double approach_deg) const {
  HandPose pose;
  pose.palm_angle_deg = approach_deg;
  pose.palm = -start_distance_mm() * unit_deg(approach_deg);
  for (int n : kJoints)
    pose.joint_deg[static_cast<size_t>(n)] =
        std::clamp(0.0, hand_.joint_min_deg[static_cast<size_t>(n)],
                   hand_.joint_max_deg[static_cast<size_t>(n)]);
  return pose;
}

void GraspGenerator::histogram(const HandPose& pose, Histogram& h) const {
  counter_->count(place_links(hand_, pose), h);
}

namespace {

struct Loop {
  const HandModel& hand;
  const GeneratorParams& p;
  const OverlapCounter& counter;
  const ClearanceMap& clearance;
  double res;
  double max_palm_distance;
  const OverlapCounter* obstacle_counter;  ///< null without obstacles within reach
  const GraspGenerator& generator;         ///< its exact obstacle test

  /// What a pass ended with.
  struct Outcome {
    int iterations;  ///< steps taken
    bool met;        ///< main loop: the stopping rule; feasibility pass: every outer strip clear
  };

  /// The gains of one pass in eqs (10)-(12), and the least outward move of a link whose outer
  /// strip holds object (0: none).
  struct Pass {
    double alpha, lambda;
    double min_push_deg, min_push_mm;
  };

  /// Algorithm 1's loop with step control: from pose, at most GeneratorParams::max_iterations
  /// steps, until the sum of a step's changes is below stop_threshold (after min_iterations).
  /// Gains halve on a reversal, recover otherwise, and all decay after decay_after.
  Outcome converge(HandPose& pose, Gains& g) const {
    const Pass pass{p.alpha, p.lambda, 0.0, 0.0};
    Step prev;
    Histogram h, ho;
    for (int it = 0; it < p.max_iterations; ++it) {
      const auto links = place_links(hand, pose);
      const Step s = step(pose, links, forces(links, h, ho), g, pass);
      adapt_gains(s, prev, g);
      if (it >= p.decay_after) {
        for (double& x : g.joint) x *= p.decay_rate;
        g.palm *= p.decay_rate;
      }
      prev = s;
      if (it + 1 >= p.min_iterations && s.size() < p.stop_threshold) return {it + 1, true};
    }
    return {p.max_iterations, false};
  }

  /// The feasibility pass after the main loop: outward forces only, fresh gains, no decay; an
  /// outer strip that holds object moves out by at least 0.05 deg (joint) or 0.02 mm (palm).
  /// Stops as soon as no outer strip holds object or obstacle, within
  /// GeneratorParams::feasibility_iterations + 1 force evaluations.
  Outcome make_feasible(HandPose& pose) const {
    const Pass pass{0.0, 0.0, 0.05, 0.02};
    const int max_iter = p.feasibility_iterations + 1;
    Gains g;
    Step prev;
    Histogram h, ho;
    for (int it = 0; it < max_iter; ++it) {
      const auto links = place_links(hand, pose);
      Forces f = forces(links, h, ho);
      if (f.outer_clear) push_off_obstacle_polygons(links, f);
      if (f.outer_clear) return {it, true};
      const Step s = step(pose, links, f, g, pass);
      adapt_gains(s, prev, g);
      prev = s;
    }
    return {max_iter, false};
  }

  /// F(A_n), F(B_n) of eq. (9) with the obstacles' push added.
  Forces forces(const std::array<LinkFrame, kLinkCount>& links, Histogram& h, Histogram& ho) const {
    counter.count_forces(links, h);
    Forces f = forces_from(h, hand, res);
    if (obstacle_counter != nullptr) {
      obstacle_counter->count_forces(links, ho);
      add_obstacle_forces(ho, hand, res, f);
    }
    return f;
  }

  /// Feasibility pass, once the rasters show every outer strip clear: a link that still overlaps
  /// an obstacle's exact polygon is pushed out by the pass's minimum step.
  void push_off_obstacle_polygons(const std::array<LinkFrame, kLinkCount>& links, Forces& f) const {
    for (int n = 0; n < kLinkCount; ++n) {
      if (generator.obstacle_overlaps(links[static_cast<size_t>(n)])) {
        f.outer[static_cast<size_t>(n)] = 1e-12;
        f.outer_clear = false;
      }
    }
  }

  /// One step of eqs (10)-(12) under forces f at pose (links: its links), capped by
  /// limit_travel() and applied to pose. Returns the step taken.
  Step step(HandPose& pose, const std::array<LinkFrame, kLinkCount>& links, const Forces& f,
            const Gains& g, const Pass& pass) const {
    Step s;
    const double r2 =
        finger_step({0, 1, 2}, 3, f, hand, pose, g, pass.alpha, p.beta, pass.min_push_deg, s);
    const double r5 =
        finger_step({4, 5, 0}, 2, f, hand, pose, g, pass.alpha, p.beta, pass.min_push_deg, s);
    // Eq. (12): residuals of θ2 and θ5 move the palm along the inner normals of links 2 and 5;
    // the palm's own strips move it along its inner normal.
    double own = pass.lambda * f.inner[kPalm] - p.mu * f.outer[kPalm];
    if (f.outer[kPalm] > 0 && own > -pass.min_push_mm) own = -pass.min_push_mm;
    s.palm = g.palm * (p.gamma * r2 * links[2].normal + p.gamma * r5 * links[5].normal +
                       own * links[kPalm].normal);
    limit_travel(hand, p, f, clearance, links, pose, s);
    apply(pose, s);
    return s;
  }

  /// Step control: halve a gain whose step reversed since prev, else let it recover toward 1.
  void adapt_gains(const Step& s, const Step& prev, Gains& g) const {
    for (int n : kJoints) {
      const auto k = static_cast<size_t>(n);
      if (s.joint[k] * prev.joint[k] < 0) {
        g.joint[k] *= 0.5;
      } else {
        g.joint[k] = std::min(1.0, g.joint[k] * p.gain_recovery);
      }
    }
    if (dot(s.palm, prev.palm) < 0) {
      g.palm *= 0.5;
    } else {
      g.palm = std::min(1.0, g.palm * p.gain_recovery);
    }
  }

  void apply(HandPose& pose, const Step& s) const {
    for (int n : kJoints) {
      const auto k = static_cast<size_t>(n);
      pose.joint_deg[k] =
          std::clamp(pose.joint_deg[k] + s.joint[k], hand.joint_min_deg[k], hand.joint_max_deg[k]);
    }
    pose.palm = pose.palm + s.palm;
    // The palm never retreats beyond its start distance: keeps the hand inside the canvas.
    const double r = norm(pose.palm);
    if (r > max_palm_distance) pose.palm = (max_palm_distance / r) * pose.palm;
  }
};

}  // namespace

Grasp GraspGenerator::run(double approach_deg) const {
  return run_from(start_for(approach_deg));
}

HandPose GraspGenerator::start_for(double approach_deg) const {
  HandPose flat = start_pose(approach_deg);
  if (obstacles_ == nullptr || !params_.fit_starts) return flat;
  if (clear_of_obstacles(place_links(hand_, flat))) return flat;
  return fitted_start(approach_deg).value_or(flat);
}

namespace {

/// Palm offsets of a fitted start (toward the object, along the palm; mm), smallest first.
std::vector<Vec2> fit_offsets(double reach_mm) {
  constexpr double kStep = 2.5, kAlong = 20.0;
  std::vector<Vec2> out;
  for (double d = 0; d <= reach_mm + 1e-9; d += kStep) {
    for (double s = -kAlong; s <= kAlong + 1e-9; s += kStep) out.push_back({d, s});
  }
  std::stable_sort(out.begin(), out.end(), [](Vec2 a, Vec2 b) {
    const double na = a.x * a.x + a.y * a.y, nb = b.x * b.x + b.y * b.y;
    if (na != nb) return na < nb;
    return a.x > b.x;  // toward the object before along the palm; then -s before +s
  });
  return out;
}

}  // namespace

std::optional<HandPose> GraspGenerator::fit_fingers(HandPose pose, double index_from_deg,
                                                    double thumb_from_deg) const {
  constexpr double kCurlStep = 7.5;
  const ClearanceMap& map = clearance();
  const double need = params_.fit_clearance_mm, h = hand_.strip_mm;
  // A part is clear: its strips `need` from everything on the map, no obstacle polygon met.
  const auto clear = [&](const std::array<LinkFrame, kLinkCount>& links,
                         std::initializer_list<int> chain) {
    if (chain_clearance(map, links, chain, h, need) <= need) return false;
    for (int n : chain) {
      if (obstacle_overlaps(links[static_cast<size_t>(n)])) return false;
    }
    return true;
  };
  const auto set_curl = [&](std::initializer_list<int> chain, double t) {
    for (int n : chain) {
      const auto k = static_cast<size_t>(n);
      pose.joint_deg[k] = std::clamp(t, hand_.joint_min_deg[k], hand_.joint_max_deg[k]);
    }
  };
  // The first clear curl (all of a finger's joints at one angle) from `from` up, then down.
  const auto curl = [&](std::initializer_list<int> chain, double from) {
    const int k0 = static_cast<int>(std::floor(std::clamp(from, 0.0, 90.0) / kCurlStep + 1e-9));
    const int top = static_cast<int>(std::floor(90.0 / kCurlStep + 1e-9));
    for (int k = k0; k <= top; ++k) {
      set_curl(chain, k * kCurlStep);
      if (clear(place_links(hand_, pose), chain)) return true;
    }
    for (int k = k0 - 1; k >= 0; --k) {
      set_curl(chain, k * kCurlStep);
      if (clear(place_links(hand_, pose), chain)) return true;
    }
    return false;
  };
  if (!clear(place_links(hand_, pose), {kPalm})) return std::nullopt;
  if (!curl({0, 1, 2}, index_from_deg) || !curl({4, 5}, thumb_from_deg)) return std::nullopt;
  return pose;
}

std::optional<HandPose> GraspGenerator::fitted_start(double approach_deg) const {
  const double distance = start_distance_mm();
  const Vec2 u = unit_deg(approach_deg), along = rot90(u);
  for (const Vec2 off : fit_offsets(distance - radius_ * 0.25)) {
    HandPose pose = start_pose(approach_deg);
    pose.palm = -(distance - off.x) * u + off.y * along;
    if (norm(pose.palm) > distance) continue;  // the generator would pull it back at once
    if (auto fitted = fit_fingers(pose, 0, 0)) return fitted;
  }
  return std::nullopt;
}

Grasp GraspGenerator::run_from(const HandPose& start,
                               const std::array<double, kLinkCount + 1>& gains) const {
  HandPose pose = start;
  Gains g;
  auto gain = [](double x) { return std::isfinite(x) && x > 0 ? std::min(1.0, x) : 1.0; };
  for (size_t k = 0; k < g.joint.size(); ++k) g.joint[k] = gain(gains[k]);
  g.palm = gain(gains[kLinkCount]);
  const double approach_deg = start.palm_angle_deg;
  const Loop loop{hand_,
                  params_,
                  *counter_,
                  clearance(),
                  object_.resolution_mm,
                  start_distance_mm(),
                  obstacle_counter_.get(),
                  *this};
  const Loop::Outcome main = loop.converge(pose, g);
  // evaluate() judges the final pose's feasibility itself (feasible(): rasters and polygons).
  const Loop::Outcome extra = loop.make_feasible(pose);
  Grasp scored = evaluate(pose);
  for (size_t k = 0; k < g.joint.size(); ++k) scored.gains[k] = g.joint[k];
  scored.gains[kLinkCount] = g.palm;
  scored.approach_deg = approach_deg;
  scored.converged = main.met;
  scored.iterations = main.iterations + extra.iterations;
  return scored;
}

Grasp GraspGenerator::evaluate(const HandPose& pose) const {
  const auto links = place_links(hand_, pose);
  Grasp g = score(pose, links);
  g.feasible = counted_feasible(links);
  return g;
}

Grasp GraspGenerator::score(const HandPose& pose) const {
  return score(pose, place_links(hand_, pose));
}

std::optional<Grasp> GraspGenerator::score_within(const HandPose& pose, double max_depth_mm,
                                                  int first_link) const {
  const auto links = place_links(hand_, pose);
  Grasp g;
  if (!measure_contacts_within(outline_, links, hand_.strip_mm, quality_.contact_depth_mm,
                               max_depth_mm, first_link, g.contacts)) {
    return std::nullopt;
  }
  scored(pose, g);
  return g;
}

bool GraspGenerator::feasible(const HandPose& pose) const {
  return counted_feasible(place_links(hand_, pose));
}

Grasp GraspGenerator::score(const HandPose& pose,
                            const std::array<LinkFrame, kLinkCount>& links) const {
  Grasp g;
  g.contacts = measure_contacts(outline_, links, hand_.strip_mm, quality_.contact_depth_mm);
  scored(pose, g);
  return g;
}

void GraspGenerator::scored(const HandPose& pose, Grasp& g) const {
  g.approach_deg = pose.palm_angle_deg;
  g.pose = pose;
  g.enveloping = enveloping(g.contacts);
  g.quality = quality(hand_, pose.joint_deg, g.contacts, quality_);
}

bool GraspGenerator::counted_feasible(const std::array<LinkFrame, kLinkCount>& links) const {
  // feasible(links, h) without the inner strips' counts, and no further than the first outer
  // strip that holds object.
  return counter_->outer_clear(links) && clear_of_obstacles(links);
}

}  // namespace grasp
