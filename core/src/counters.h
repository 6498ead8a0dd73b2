#pragma once
// Private: the two OverlapCounter implementations.

#include <algorithm>
#include <cmath>
#include <memory>

#include "grasp/core/generator.h"

namespace grasp {

std::unique_ptr<OverlapCounter> make_fast_counter(const ObjectImage& object);
std::unique_ptr<OverlapCounter> make_literal_counter(const ObjectImage& object,
                                                     double canvas_half_mm);

}  // namespace grasp
