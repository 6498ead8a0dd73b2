#include "grasp/core/geometry.h"

#include <algorithm>
#include <numbers>
#include <string>

namespace grasp {

Vec2 unit_deg(double angle_deg) {
  double a = std::fmod(angle_deg, 360.0);
  if (a < 0) a += 360.0;
  const double quarter = std::floor(a / 90.0);
  const double r = a - 90.0 * quarter;  // exact for integer and binary-fraction degrees
  const double rad = r * (std::numbers::pi / 180.0);
  Vec2 v{std::cos(rad), std::sin(rad)};
  for (int q = 0; q < static_cast<int>(quarter) % 4; ++q) v = rot90(v);
  return v;
}

double signed_area(const Polygon& poly) {
  double twice = 0;
  const size_t n = poly.size();
  for (size_t k = 0; k < n; ++k) twice += cross(poly[k], poly[(k + 1) % n]);
  return 0.5 * twice;
}

Vec2 area_centroid(const Polygon& poly) {
  // Relative to the first vertex for accuracy far from the origin.
  const Vec2 o = poly.front();
  double a2 = 0, cx = 0, cy = 0;
  const size_t n = poly.size();
  for (size_t k = 0; k < n; ++k) {
    const Vec2 p = poly[k] - o, q = poly[(k + 1) % n] - o;
    const double c = cross(p, q);
    a2 += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
  }
  return {o.x + cx / (3.0 * a2), o.y + cy / (3.0 * a2)};
}

Box bounding_box(const Polygon& poly) {
  Box b{poly.front(), poly.front()};
  for (const Vec2& p : poly) {
    b.min.x = std::min(b.min.x, p.x);
    b.min.y = std::min(b.min.y, p.y);
    b.max.x = std::max(b.max.x, p.x);
    b.max.y = std::max(b.max.y, p.y);
  }
  return b;
}

double max_radius(const Polygon& poly, Vec2 c) {
  double r = 0;
  for (const Vec2& p : poly) r = std::max(r, norm(p - c));
  return r;
}

Result<Polygon> clean_polygon(const Polygon& poly) {
  for (size_t k = 0; k < poly.size(); ++k) {
    if (!std::isfinite(poly[k].x) || !std::isfinite(poly[k].y)) {
      return Error{ErrorCode::kInvalidArgument,
                   "polygon vertex " + std::to_string(k) + " is not a finite number"};
    }
    if (std::abs(poly[k].x) > 1e6 || std::abs(poly[k].y) > 1e6) {
      return Error{ErrorCode::kInvalidArgument,
                   "polygon vertex " + std::to_string(k) +
                       " lies more than 1e6 mm (1 km) from the origin; send coordinates in mm "
                       "(or set units)"};
    }
  }
  Polygon out;
  out.reserve(poly.size());
  for (const Vec2& p : poly) {
    if (out.empty() || !(out.back() == p)) out.push_back(p);
  }
  while (out.size() > 1 && out.front() == out.back()) out.pop_back();
  if (out.size() < 3) {
    return Error{ErrorCode::kDegenerateObject,
                 "polygon needs at least 3 distinct vertices, got " + std::to_string(out.size())};
  }
  const Box b = bounding_box(out);
  const double extent = std::max(b.max.x - b.min.x, b.max.y - b.min.y);
  if (!(std::abs(signed_area(out)) > 1e-9 * extent * extent) || extent <= 0) {
    return Error{ErrorCode::kDegenerateObject,
                 "polygon has zero area (its vertices are collinear or coincide)"};
  }
  return out;
}

}  // namespace grasp
