// The free-space search (our addition to the paper, docs/method.md, "Obstacles"): where the sweep
// finds no good enveloping grasp between obstacles, Algorithm 1 is run from sampled palm poses
// that fit between them, and the best enveloping results are refined.

#include "free_space_search.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>

namespace grasp::detail {
namespace {

/// Uniform in [0, 1) from the generator's own bits (the same on every platform).
double uniform(std::mt19937& rng) {
  return static_cast<double>(rng()) / 4294967296.0;
}

/// The outline's extent from the centroid toward -u: where a palm facing +u first meets it.
double support(const Polygon& poly, Vec2 u) {
  double s = 0;
  for (const Vec2& v : poly) s = std::max(s, -dot(v, u));
  return s;
}

/// Arc length along poly at the end of each edge (edge k runs from poly[k] to poly[k + 1]).
std::vector<double> arc_lengths(const Polygon& poly) {
  std::vector<double> out;
  double total = 0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    total += norm(poly[(k + 1) % poly.size()] - poly[k]);
    out.push_back(total);
  }
  return out;
}

/// A palm facing a point of the outline drawn uniformly in arc length (at `at` in [0, 1)), along
/// the outline's inward normal there turned by `turn_deg`, its inner strip `gap` mm off the point.
HandPose palm_on_outline(const Polygon& poly, const std::vector<double>& arcs, double inward,
                         double at, double turn_deg, double gap, double h) {
  const double s = at * arcs.back();
  const auto k =
      static_cast<std::size_t>(std::lower_bound(arcs.begin(), arcs.end(), s) - arcs.begin()) %
      poly.size();
  const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
  const double len = std::max(1e-12, norm(b - a));
  const Vec2 point = a + std::clamp(1.0 - (arcs[k] - s) / len, 0.0, 1.0) * (b - a);
  const Vec2 in = inward * rot90((1.0 / len) * (b - a));
  HandPose pose;
  pose.palm_angle_deg = std::atan2(in.y, in.x) * 180.0 / std::numbers::pi + turn_deg;
  pose.palm = point - (h + gap) * unit_deg(pose.palm_angle_deg);
  return pose;
}

/// The draws, two kinds in turn: (even) palm angles stratified over the circle, the palm facing
/// the centroid off the outline's support line, moved along itself; (odd) the palm facing a point
/// of the outline along its inward normal (±15°), which reaches into concave stretches. Then the
/// fingers' first curls. Only the clear ones (fit_fingers) are kept.
std::vector<HandPose> sample_starts(const RefineContext& ctx, const FreeSpaceParams& fp,
                                    const StopPredicate& stop, int& sampled, bool& stopped) {
  const HandModel& hand = ctx.params.hand;
  const double h = hand.strip_mm, half_palm = 0.5 * hand.length(kPalm);
  const double limit = ctx.generator.start_distance_mm();
  const Polygon& poly = ctx.outline.polygon();
  const std::vector<double> arcs = arc_lengths(poly);
  const double inward = signed_area(poly) > 0 ? 1.0 : -1.0;  // rot90 of a ccw edge points in
  std::mt19937 rng(fp.seed);
  std::vector<HandPose> out;
  for (int i = 0; i < fp.samples; ++i) {
    if (stop && stop()) {
      stopped = true;
      return out;
    }
    ++sampled;
    const double a = uniform(rng), gap = 2.5 + 3.0 * uniform(rng), b = uniform(rng);
    const double index_curl = 60.0 * uniform(rng), thumb_curl = 60.0 * uniform(rng);
    HandPose pose;
    if (i % 2 == 0) {
      const double angle = 360.0 * (i + a) / fp.samples;
      const Vec2 u = unit_deg(angle);
      pose.palm_angle_deg = angle;
      pose.palm = -(support(poly, u) + h + gap) * u + (2 * b - 1) * 0.6 * half_palm * rot90(u);
    } else {
      pose = palm_on_outline(poly, arcs, inward, (i + a) / fp.samples, 30.0 * (b - 0.5), gap, h);
    }
    if (norm(pose.palm) > limit) continue;  // Algorithm 1 keeps the palm within its start distance
    if (auto fitted = ctx.generator.fit_fingers(pose, index_curl, thumb_curl)) {
      out.push_back(*fitted);
    }
  }
  return out;
}

bool ranks_higher(const Grasp& a, const Grasp& b, Rank rank) {
  if (rank == Rank::kQRobust && a.q_robust != b.q_robust) return a.q_robust > b.q_robust;
  return a.quality.q > b.quality.q;
}

}  // namespace

FreeSpaceOutcome free_space_search(const RefineContext& ctx, const Executor& exec,
                                   const StopPredicate& stop) {
  const SearchParams& sp = ctx.params.search;
  const FreeSpaceParams& fp = sp.free_space;
  FreeSpaceOutcome out;
  out.report.ran = true;
  std::atomic<bool> cancelled{false};
  const StopPredicate latched = [&] {
    if (!cancelled.load(std::memory_order_relaxed) && stop && stop()) cancelled.store(true);
    return cancelled.load(std::memory_order_relaxed);
  };
  bool stopped = false;
  const std::vector<HandPose> starts = sample_starts(ctx, fp, latched, out.report.sampled, stopped);
  if (stopped) {
    out.cancelled = true;
    return out;
  }
  out.report.runs = static_cast<int>(starts.size());
  std::vector<Grasp> runs(starts.size());
  exec(starts.size(), [&](size_t k) {
    if (latched()) return;
    Grasp g = ctx.generator.run_from(starts[k]);
    g.from_free_space = true;
    g.q_robust = offset_min(ctx.generator, g, sp.robust_offset_mm);
    runs[k] = g;
  });
  if (cancelled.load()) {
    out.cancelled = true;
    return out;
  }
  // The best enveloping runs, by the rank score; ties keep the earlier draw.
  std::vector<size_t> good;
  for (size_t k = 0; k < runs.size(); ++k) {
    if (runs[k].feasible && runs[k].enveloping) good.push_back(k);
  }
  out.report.enveloping = static_cast<int>(good.size());
  std::stable_sort(good.begin(), good.end(),
                   [&](size_t a, size_t b) { return ranks_higher(runs[a], runs[b], sp.rank); });
  good.resize(std::min(good.size(), static_cast<size_t>(fp.refine_grasps)));
  out.grasps.resize(good.size());
  exec(good.size(), [&](size_t i) {
    if (latched()) return;
    out.grasps[i] =
        sp.refine.enabled ? refine_grasp(ctx, runs[good[i]], kNoCap, latched) : runs[good[i]];
    out.grasps[i].from_free_space = true;
  });
  if (cancelled.load()) {
    out.cancelled = true;
    return out;
  }
  out.report.refined = sp.refine.enabled ? static_cast<int>(good.size()) : 0;
  std::stable_sort(out.grasps.begin(), out.grasps.end(),
                   [&](const Grasp& a, const Grasp& b) { return ranks_higher(a, b, sp.rank); });
  return out;
}

}  // namespace grasp::detail
