#pragma once
// Internal: JSON names of the core's parameter fields, one table per struct, shared by request
// reading, response writing and error pointers so the names cannot drift apart.

#include <array>
#include <string_view>

#include "grasp/core/search.h"

namespace grasp::api::detail {

template <typename P>
struct DoubleField {
  std::string_view name;
  double P::*member;
};
template <typename P>
struct IntField {
  std::string_view name;
  int P::*member;
};

inline constexpr std::array<DoubleField<QualityParams>, 4> kQualityFields = {{
    {"s_ind", &QualityParams::s_ind},
    {"s_th", &QualityParams::s_th},
    {"s_p", &QualityParams::s_p},
    {"contact_depth_mm", &QualityParams::contact_depth_mm},
}};

inline constexpr std::array<DoubleField<GeneratorParams>, 14> kGeneratorDoubles = {{
    {"alpha", &GeneratorParams::alpha},
    {"beta", &GeneratorParams::beta},
    {"lambda", &GeneratorParams::lambda},
    {"mu", &GeneratorParams::mu},
    {"gamma", &GeneratorParams::gamma},
    {"max_step_fraction", &GeneratorParams::max_step_fraction},
    {"contact_step_fraction", &GeneratorParams::contact_step_fraction},
    {"approach_fraction", &GeneratorParams::approach_fraction},
    {"free_speedup", &GeneratorParams::free_speedup},
    {"stop_threshold", &GeneratorParams::stop_threshold},
    {"decay_rate", &GeneratorParams::decay_rate},
    {"gain_recovery", &GeneratorParams::gain_recovery},
    {"start_clearance_mm", &GeneratorParams::start_clearance_mm},
    {"advance_max_steps", &GeneratorParams::advance_max_steps},
}};

inline constexpr std::array<IntField<GeneratorParams>, 5> kGeneratorInts = {{
    {"min_iterations", &GeneratorParams::min_iterations},
    {"max_iterations", &GeneratorParams::max_iterations},
    {"decay_after", &GeneratorParams::decay_after},
    {"feasibility_iterations", &GeneratorParams::feasibility_iterations},
    {"advance_rounds", &GeneratorParams::advance_rounds},
}};

/// "alternatives" (an int that may also be given top-level) is handled on its own.
inline constexpr std::array<DoubleField<SearchParams>, 8> kSearchDoubles = {{
    {"from_deg", &SearchParams::from_deg},
    {"to_deg", &SearchParams::to_deg},
    {"step_deg", &SearchParams::step_deg},
    {"alternative_separation_deg", &SearchParams::alternative_separation_deg},
    {"warm_gain_floor", &SearchParams::warm_gain_floor},
    {"robust_window_deg", &SearchParams::robust_window_deg},
    {"robust_offset_mm", &SearchParams::robust_offset_mm},
    {"robust_replan_turn_deg", &SearchParams::robust_replan_turn_deg},
}};
inline constexpr std::array<IntField<SearchParams>, 3> kSearchInts = {{
    {"warm_chunk", &SearchParams::warm_chunk},
    {"robust_replans", &SearchParams::robust_replans},
    {"robust_replan_candidates", &SearchParams::robust_replan_candidates},
}};
/// "mode" ("fast" or "exhaustive"), "warm_start" (a bool) and "rank" ("q_robust" or "q") are read
/// and written next to these.

}  // namespace grasp::api::detail
