#pragma once
// Request fixtures for the api tests: shapes generated here, in mm.

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "grasp/api/problem.h"

namespace grasp::api::testing {

using nlohmann::json;

/// A regular n-gon approximating a disc of the given diameter, [[x, y], ...].
inline json disc_polygon(double diameter = 60.0, int n = 64, double scale = 1.0) {
  json poly = json::array();
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    poly.push_back({scale * diameter / 2 * std::cos(a), scale * diameter / 2 * std::sin(a)});
  }
  return poly;
}

/// A plan request that runs fast: 36 approach angles.
inline json coarse_request(json polygon = disc_polygon()) {
  return {{"object", {{"polygon", std::move(polygon)}}},
          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
}

inline std::string slug(const Problem& p) {
  return std::string(problem_slug(p));
}

}  // namespace grasp::api::testing
