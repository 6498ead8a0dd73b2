#pragma once
// The refinement stage's steps, shared by Planner::refine and Planner::search (private).

#include <limits>

#include "grasp/core/search.h"

namespace grasp::detail {

/// min(Q, the Q of g's pose with the palm moved by ±offset_mm along the palm and across it); a
/// moved pose counts 0 when it stops enveloping while g envelops (docs/method.md).
double offset_min(const GraspGenerator& gen, const Grasp& g, double offset_mm);

/// What the refinement reads: the object frame's generator and outline, the plan's parameters.
struct RefineContext {
  const GraspGenerator& generator;
  const Outline& outline;
  const PlanParams& params;
  double torque_scale;  ///< λ of the closure check, 1/mm (1 / the object's largest radius)
};

/// Refines start (object frame, scored by generator.evaluate, q_robust set) when it is feasible
/// and enveloping; cap bounds q_robust from above (the neighbouring approaches' terms in a
/// search, infinity otherwise). Deterministic: the same start gives the same grasp on any thread.
Grasp refine_grasp(const RefineContext& ctx, const Grasp& start, double cap,
                   const StopPredicate& stop);

inline constexpr double kNoCap = std::numeric_limits<double>::infinity();

}  // namespace grasp::detail
