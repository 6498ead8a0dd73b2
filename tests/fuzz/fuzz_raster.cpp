// Fuzz target: polygon validation and rasterisation. The input bytes become a plan REQUEST built
// as JSON values (so NaN, Inf and 1e308 reach the validation, which JSON text cannot carry):
// polygon vertices, units, raster resolution, coverage and supersample. The API validation
// (prepare_plan: clean, canonicalise, hash) runs first; a valid request is rasterised (at most
// 2^20 pixels here, so one input stays cheap) and checked, then Planner::create and one generator
// run at one approach angle (no sweep).
//
// Raster check for simple polygons: the summed coverage equals the polygon's area up to the
// pixels its boundary crosses, |sum - area| <= 2 * perimeter * res + (4 n + 4) * res^2.

#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_check.h"
#include "grasp/api/request.h"
#include "grasp/api/service.h"
#include "grasp/core/geometry.h"
#include "grasp/core/raster.h"
#include "grasp/core/search.h"

namespace {

using grasp::Polygon;
using grasp::Vec2;
using grasp::fuzz::checked;
using grasp::fuzz::fail;
using nlohmann::json;

constexpr std::int64_t kMaxPixels = 1 << 20;

double coordinate(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 15)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return in.ConsumeBool() ? 1e308 : -1e308;
    case 3:
      return in.ConsumeFloatingPoint<double>();
    case 4:
      return in.ConsumeIntegralInRange<int>(-1000, 1000) * 1e-9;
    default:  // a grid of 1/16 mm within +-2048 mm: shapes the hand can wrap
      return in.ConsumeIntegral<std::int16_t>() / 16.0;
  }
}

double resolution(FuzzedDataProvider& in) {
  static const double kChoices[] = {0.5, 1.0, 0.25, 2.0, 0.01, 10.0, 0.009, 0.0, -1.0};
  if (in.ConsumeBool()) return in.PickValueInArray(kChoices);
  return in.ConsumeFloatingPointInRange<double>(0.005, 12.0);
}

json make_request(FuzzedDataProvider& in) {
  json request = json::object();
  static const char* kUnits[] = {"mm", "cm", "m", "in"};
  if (in.ConsumeBool()) request["units"] = in.PickValueInArray(kUnits);
  json raster = json::object();
  if (in.ConsumeBool()) raster["resolution_mm"] = resolution(in);
  if (in.ConsumeBool()) raster["coverage"] = in.ConsumeBool() ? "binary" : "area";
  if (in.ConsumeBool()) raster["supersample"] = in.ConsumeIntegralInRange<int>(-1, 33);
  if (!raster.empty()) request["raster"] = raster;
  const double approach = in.ConsumeIntegralInRange<int>(0, 359);
  request["search"] = {{"from_deg", approach}, {"to_deg", approach}, {"step_deg", 1}};
  json polygon = json::array();
  const int n = in.ConsumeIntegralInRange<int>(0, 40);
  for (int k = 0; k < n && in.remaining_bytes() > 0; ++k) {
    polygon.push_back({coordinate(in), coordinate(in)});
  }
  request["object"] = {{"polygon", polygon}};
  return request;
}

/// Proper or touching intersection of segments ab and cd (exact for the fuzz grid's values).
bool segments_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const auto orient = [](Vec2 p, Vec2 q, Vec2 r) {
    const double v = grasp::cross(q - p, r - p);
    return (v > 0) - (v < 0);
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  const auto on = [](Vec2 p, Vec2 q, Vec2 r) {  // r on segment pq, given collinear
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  return (o1 == 0 && on(a, b, c)) || (o2 == 0 && on(a, b, d)) || (o3 == 0 && on(c, d, a)) ||
         (o4 == 0 && on(c, d, b));
}

bool simple(const Polygon& p) {
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbours share a vertex
      if (segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

void check_raster(const Polygon& contour, const grasp::RasterParams& params,
                  const grasp::ObjectImage& img) {
  const double res = params.resolution_mm;
  const auto pixels = static_cast<std::size_t>(img.window.width) * img.window.height;
  if (img.window.width <= 0 || img.window.height <= 0 || img.value.size() != pixels) {
    fail("raster window " + std::to_string(img.window.width) + " x " +
         std::to_string(img.window.height) + " holds " + std::to_string(img.value.size()));
  }
  for (const std::uint16_t v : img.value) {
    if (v > grasp::kFull) fail("pixel value " + std::to_string(v) + " above kFull");
  }
  if (!simple(contour)) return;
  double perimeter = 0;
  for (std::size_t k = 0; k < contour.size(); ++k) {
    perimeter += grasp::norm(contour[(k + 1) % contour.size()] - contour[k]);
  }
  const double area = std::abs(grasp::signed_area(contour));
  const double covered = static_cast<double>(img.total()) / grasp::kFull * res * res;
  const double n = static_cast<double>(contour.size());
  const double slack = 2.0 * perimeter * res + (4.0 * n + 4.0) * res * res;
  if (!(std::abs(covered - area) <= slack)) {
    fail("raster covers " + std::to_string(covered) + " mm^2 of a polygon of " +
         std::to_string(area) + " mm^2 (slack " + std::to_string(slack) + ")");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const json request = make_request(in);
  grasp::fuzz::guarded("polygon validation and rasterisation", [&] {
    const auto prepared = grasp::api::prepare_plan(request);
    const grasp::api::PreparedPlan* plan = checked(prepared, "prepare_plan");
    if (plan == nullptr) return;
    const Polygon& contour = plan->canonical.contour;
    for (const Vec2& v : contour) {
      if (!std::isfinite(v.x) || !std::isfinite(v.y)) fail("non-finite canonical vertex");
    }
    const auto img = grasp::rasterize(contour, plan->params.raster, kMaxPixels);
    if (!img) return;  // over kMaxPixels here (the server's limit is larger)
    check_raster(contour, plan->params.raster, img.value());
    auto planner = grasp::Planner::create(contour, plan->params);
    if (!planner) {
      checked(grasp::api::ApiResult<int>(grasp::api::problem_from_error(planner.error())),
              "Planner::create");
      return;
    }
    planner->generate(plan->params.search.from_deg);
  });
  return 0;
}
