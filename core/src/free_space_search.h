#pragma once
// The free-space search for parts in clutter (private; docs/method.md, "Obstacles").

#include <vector>

#include "refine.h"

namespace grasp::detail {

struct FreeSpaceOutcome {
  std::vector<Grasp> grasps;  ///< refined feasible enveloping grasps (object frame), best first
  FreeSpaceReport report;
  bool cancelled = false;  ///< stop fired: the outcome is partial and must not be used
};

/// Samples FreeSpaceParams::samples palm poses around the part (object frame of ctx), in turn
/// facing the centroid a little off the outline's support line (offset along the palm) and
/// facing a point of the outline along its inward normal; fits the fingers
/// (GraspGenerator::fit_fingers) from random curls; runs Algorithm 1
/// from every clear one (in exec, each into its own slot) and refines the best enveloping ones.
/// Deterministic for any thread count: the draws are serial from a seeded std::mt19937.
FreeSpaceOutcome free_space_search(const RefineContext& ctx, const Executor& exec,
                                   const StopPredicate& stop);

}  // namespace grasp::detail
