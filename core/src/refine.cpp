// The refinement stage (our addition to the paper, docs/method.md): a deterministic pattern
// search of the rank score over the palm pose and the joint angles, from a generator grasp.

#include "refine.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "grasp/core/closure.h"

namespace grasp::detail {

double offset_min(const GraspGenerator& gen, const Grasp& g, double offset_mm) {
  double out = g.quality.q;
  if (!(offset_mm > 0)) return out;
  const Vec2 across = unit_deg(g.pose.palm_angle_deg);
  const Vec2 along = rot90(across);
  for (const Vec2 d : {along, -along, across, -across}) {
    HandPose moved = g.pose;
    moved.palm = moved.palm + offset_mm * d;
    const Grasp m = gen.score(moved);  // its feasibility is not read
    // Not the moved pose's feasibility: the feasibility pass leaves links at the edge of their
    // outer strips, so nearly any rigid move of the closed hand reaches into one.
    out = std::min(out, g.enveloping && !m.enveloping ? 0.0 : m.quality.q);
  }
  return out;
}

namespace {

/// The pose as 8 numbers: palm x, y (mm), palm angle (deg), joints 0, 1, 2, 4, 5 (deg).
constexpr int kDims = 8;
using Vec8 = std::array<double, kDims>;
constexpr std::array<int, 5> kJointOf = {0, 1, 2, 4, 5};

Vec8 to_vec(const HandPose& p) {
  Vec8 v{p.palm.x, p.palm.y, p.palm_angle_deg};
  for (int k = 0; k < 5; ++k) v[3 + k] = p.joint_deg[static_cast<size_t>(kJointOf[k])];
  return v;
}

HandPose to_pose(const Vec8& v, const HandModel& hand) {
  HandPose p;
  p.palm = {v[0], v[1]};
  p.palm_angle_deg = v[2];
  for (int k = 0; k < 5; ++k) {
    const auto n = static_cast<size_t>(kJointOf[k]);
    p.joint_deg[n] = std::clamp(v[3 + k], hand.joint_min_deg[n], hand.joint_max_deg[n]);
  }
  return p;
}

/// Units of a move per mm of travel of the farthest hand point it moves: mm for the palm's
/// position, degrees for its angle and the joints.
Vec8 travel_scale(const HandModel& hand) {
  constexpr double kDeg = 180.0 / std::numbers::pi;
  const double hand_reach =
      0.5 * hand.length(kPalm) + std::max(hand.index_length_mm(), hand.thumb_length_mm());
  Vec8 s{1.0, 1.0, kDeg / hand_reach};
  for (int k = 0; k < 5; ++k) s[3 + k] = kDeg / joint_reach_mm(hand, kJointOf[k]);
  return s;
}

/// The deepest penetration of the object into any inner strip A_n (mm, clipped to h).
double deepest_mm(const Grasp& g) {
  double d = 0;
  for (const auto& c : g.contacts) {
    if (c) d = std::max(d, c->depth_mm);
  }
  return d;
}

/// The link of the deepest contact (0 when none touches).
int deepest_link(const Grasp& g) {
  int out = 0;
  double d = -1;
  for (int n = 0; n < kLinkCount; ++n) {
    const auto& c = g.contacts[static_cast<size_t>(n)];
    if (c && c->depth_mm > d) {
      d = c->depth_mm;
      out = n;
    }
  }
  return out;
}

/// The rank score, compared lexicographically: (q_robust, Q) or (Q) alone.
struct Score {
  double robust = 0, q = 0;
};

class PatternSearch {
 public:
  PatternSearch(const RefineContext& ctx, const Grasp& start, double cap, const StopPredicate& stop)
      : ctx_(ctx),
        rp_(ctx.params.search.refine),
        robust_(ctx.params.search.rank == Rank::kQRobust),
        cap_(cap),
        stop_(stop),
        start_depth_(deepest_mm(start)),
        start_closure_(form_closure(start.pose)),
        deepest_link_(deepest_link(start)),
        best_(start),
        x_(to_vec(start.pose)),
        scale_(travel_scale(ctx.params.hand)) {
    score_ = {std::min(start.q_robust, cap_), start.quality.q};
  }

  /// Polls the directions at one step; on a success keeps going that way, twice as far each
  /// time, and polls again; after a poll without one halves the step.
  Grasp run() {
    std::mt19937 rng(20261217u);  // a fixed seed: the same start always takes the same path
    double step = rp_.step_mm;
    while (step >= rp_.min_step_mm && !out_of_budget()) {
      bool improved = false;
      for (const Vec8& d : directions(rng)) {
        if (out_of_budget()) break;
        if (!try_move(d, step)) continue;
        improved = true;
        // Keep going the way that worked, twice as far each time, while it still improves.
        for (double k = 2; k <= 16 && !out_of_budget() && try_move(d, k * step); k *= 2) {
        }
        break;
      }
      if (!improved) step *= 0.5;
    }
    return finish();
  }

  int evaluations() const { return evaluations_; }
  int accepted() const { return accepted_; }

 private:
  bool out_of_budget() {
    if (stopped_ || evaluations_ >= rp_.max_evaluations) return true;
    if (stop_ && stop_()) stopped_ = true;
    return stopped_;
  }

  /// The 16 coordinate directions and rp_.random_directions unit directions drawn from rng
  /// (uniform components from the generator's own bits, so every platform draws the same).
  std::vector<Vec8> directions(std::mt19937& rng) const {
    std::vector<Vec8> out;
    for (int i = 0; i < kDims; ++i) {
      for (const double sign : {1.0, -1.0}) {
        Vec8 d{};
        d[static_cast<size_t>(i)] = sign;
        out.push_back(d);
      }
    }
    for (int r = 0; r < rp_.random_directions; ++r) {
      Vec8 d{};
      double len = 0;
      for (double& c : d) {
        c = 2.0 * (static_cast<double>(rng()) / 4294967296.0) - 1.0;
        len += c * c;
      }
      len = std::sqrt(len);
      if (len < 1e-9) continue;
      for (double& c : d) c /= len;
      out.push_back(d);
    }
    return out;
  }

  /// A pose scored without its feasibility (try_move asks for it when the score is worth it);
  /// nullopt when a contact goes deeper than the start's deepest (a rule of try_move), found
  /// from the link that was deepest in the pose kept, the likeliest to.
  std::optional<Grasp> score(const HandPose& p) {
    ++evaluations_;
    return ctx_.generator.score_within(p, start_depth_ + 1e-9, deepest_link_);
  }

  bool form_closure(const HandPose& pose) const {
    const auto links = place_links(ctx_.params.hand, pose);
    auto closed = grasp::form_closure(grasp_contacts(ctx_.outline, links, ctx_.params.hand.strip_mm,
                                                     ctx_.params.quality.contact_depth_mm),
                                      {0, 0}, ctx_.torque_scale);
    return closed.ok() && *closed;
  }

  static bool better(const Score& a, const Score& b, bool robust) {
    constexpr double kEps = 1e-9;
    if (robust && a.robust > b.robust + kEps) return true;
    if (robust && a.robust < b.robust - kEps) return false;
    return a.q > b.q + kEps;
  }

  /// Scores x_ + step · scale ⊙ d; keeps it when it passes every rule and scores higher.
  bool try_move(const Vec8& d, double step) {
    Vec8 y = x_;
    for (size_t i = 0; i < y.size(); ++i) y[i] += step * scale_[i] * d[i];
    const HandPose pose = to_pose(y, ctx_.params.hand);
    // Scored from the outline first: most poses fail on their depth or their Q, and need no
    // raster counts.
    std::optional<Grasp> scored = score(pose);
    if (!scored || !scored->enveloping) return false;
    Grasp& g = *scored;
    // q_robust <= Q: a pose whose Q (capped) cannot beat the current score is not worth more.
    Score s{std::min(g.quality.q, cap_), g.quality.q};
    if (!better(s, score_, robust_)) return false;
    g.feasible = ctx_.generator.feasible(pose);
    if (!g.feasible) return false;
    if (start_closure_ && !form_closure(pose)) return false;
    if (robust_) {
      evaluations_ += 4;
      g.q_robust = offset_min(ctx_.generator, g, ctx_.params.search.robust_offset_mm);
      s.robust = std::min(g.q_robust, cap_);
      if (!better(s, score_, robust_)) return false;
    }
    deepest_link_ = deepest_link(g);
    best_ = g;
    score_ = s;
    x_ = to_vec(pose);
    ++accepted_;
    return true;
  }

  Grasp finish() {
    if (accepted_ > 0 && !robust_) {
      evaluations_ += 4;
      best_.q_robust = offset_min(ctx_.generator, best_, ctx_.params.search.robust_offset_mm);
    }
    best_.q_robust = std::min(best_.q_robust, cap_);
    return best_;
  }

  const RefineContext& ctx_;
  const RefineParams& rp_;
  bool robust_;
  double cap_;
  const StopPredicate& stop_;
  double start_depth_;
  bool start_closure_;
  int deepest_link_;
  Grasp best_;
  Vec8 x_;
  Vec8 scale_;
  Score score_;
  int evaluations_ = 0;
  int accepted_ = 0;
  bool stopped_ = false;
};

}  // namespace

Grasp refine_grasp(const RefineContext& ctx, const Grasp& start, double cap,
                   const StopPredicate& stop) {
  Grasp out = start;
  out.refinement = {};
  if (!start.feasible || !start.enveloping) return out;
  PatternSearch search(ctx, start, cap, stop);
  out = search.run();
  out.approach_deg = start.approach_deg;
  out.converged = start.converged;
  out.iterations = start.iterations;
  out.gains = start.gains;
  out.from_replan = start.from_replan;
  out.from_free_space = start.from_free_space;
  out.refinement = {true, start.quality.q, std::min(start.q_robust, cap), search.evaluations(),
                    search.accepted()};
  return out;
}

}  // namespace grasp::detail
