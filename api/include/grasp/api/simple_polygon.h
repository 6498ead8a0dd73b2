#pragma once
// Whether a polygon is simple (its boundary neither crosses nor touches itself), by the same sweep
// that refuses such polygons in requests (request.cpp).

#include "grasp/core/geometry.h"

namespace grasp::api::detail {

bool is_simple_polygon(const Polygon& polygon);

}  // namespace grasp::api::detail
