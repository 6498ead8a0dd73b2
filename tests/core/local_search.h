#pragma once
// An independent plain random local search of a grasp, with the refinement's acceptance rules
// restated from docs/method.md: the oracle the refinement is tested against. It uses only the
// public API (Planner::evaluate and the closure metrics), draws Gaussian moves of all eight pose
// numbers at once and keeps a move when it scores higher.

#include <algorithm>
#include <random>

#include "grasp/core/closure.h"
#include "grasp/core/search.h"

namespace grasp::testing {

struct LocalSearchResult {
  double start = 0;  ///< the start's score (Q or q_robust as ranked)
  double found = 0;  ///< the best score found
  int accepted = 0;
};

inline double deepest_penetration_mm(const Grasp& g) {
  double d = 0;
  for (const auto& c : g.contacts) {
    if (c) d = std::max(d, c->depth_mm);
  }
  return d;
}

/// Form closure of a pose given in the caller frame, measured as the API measures it: contacts
/// on the caller-frame outline, torques about the centroid scaled by 1 / the largest radius.
inline bool caller_form_closure(const Planner& planner, const Outline& caller_outline,
                                const HandPose& pose) {
  const auto links = place_links(planner.params().hand, pose);
  const auto contacts = grasp_contacts(caller_outline, links, planner.params().hand.strip_mm,
                                       planner.params().quality.contact_depth_mm);
  auto m = closure_metrics(contacts, planner.object().centroid,
                           1.0 / planner.object().max_radius_mm, 0.0);
  return m.ok() && m->form_closure;
}

/// `tries` random moves from start (caller frame) in rounds of shrinking spread: palm position
/// sigma_mm, palm angle and joints sigma_deg, a third of each every third of the tries. Score:
/// the rank of planner.params().search (q_robust of Planner::evaluate, i.e. palm offsets only,
/// capped by `cap`; or Q). Accepts only feasible, enveloping poses no deeper in the object than
/// the start, within the joint limits, keeping form closure when the start has it.
inline LocalSearchResult random_local_search(const Planner& planner, const Polygon& caller_polygon,
                                             const Grasp& start, double cap, int tries,
                                             unsigned seed, double sigma_mm = 0.4,
                                             double sigma_deg = 0.6) {
  const bool robust = planner.params().search.rank == Rank::kQRobust;
  const HandModel& hand = planner.params().hand;
  const Outline outline(caller_polygon);
  const Grasp s0 = planner.evaluate(start.pose);
  const double depth0 = deepest_penetration_mm(s0);
  const bool closure0 = caller_form_closure(planner, outline, s0.pose);
  auto score = [&](const Grasp& g) { return robust ? std::min(g.q_robust, cap) : g.quality.q; };
  LocalSearchResult out;
  out.start = score(s0);
  out.found = out.start;
  HandPose x = s0.pose;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int t = 0; t < tries; ++t) {
    const double shrink = t < tries / 3 ? 1.0 : t < 2 * tries / 3 ? 0.3 : 0.1;
    HandPose y = x;
    y.palm = y.palm + Vec2{shrink * sigma_mm * n01(rng), shrink * sigma_mm * n01(rng)};
    y.palm_angle_deg += shrink * sigma_deg * n01(rng);
    bool in_limits = true;
    for (int j : kJoints) {
      const auto k = static_cast<size_t>(j);
      y.joint_deg[k] += shrink * sigma_deg * n01(rng);
      in_limits = in_limits && y.joint_deg[k] >= hand.joint_min_deg[k] &&
                  y.joint_deg[k] <= hand.joint_max_deg[k];
    }
    if (!in_limits) continue;
    const Grasp g = planner.evaluate(y);
    if (!g.feasible || !g.enveloping || deepest_penetration_mm(g) > depth0 + 1e-9) continue;
    if (!(score(g) > out.found + 1e-9)) continue;
    if (closure0 && !caller_form_closure(planner, outline, y)) continue;
    out.found = score(g);
    x = y;
    ++out.accepted;
  }
  return out;
}

}  // namespace grasp::testing
