#include "grasp/core/obstacles.h"

#include <algorithm>
#include <cmath>

namespace grasp {
namespace {

bool boxes_meet(const Box& a, const Box& b) {
  return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y;
}

Box quad_box(const std::array<Vec2, 4>& q) {
  Box b{q[0], q[0]};
  for (const Vec2& p : q) {
    b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
    b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
  }
  return b;
}

double orient(Vec2 a, Vec2 b, Vec2 c) {
  return cross(b - a, c - a);
}

bool on_segment(Vec2 a, Vec2 b, Vec2 p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

/// Closed segments ab and cd share a point.
bool segments_meet(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d);
  const double o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0))) {
    return true;
  }
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

/// Even-odd point in polygon (the boundary may go either way; the edge tests catch it).
bool inside(const Polygon& poly, Vec2 p) {
  bool in = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) {
      in = !in;
    }
  }
  return in;
}

/// Convex quad (either orientation) holds p, boundary included.
bool quad_holds(const std::array<Vec2, 4>& q, Vec2 p) {
  bool pos = false, neg = false;
  for (std::size_t k = 0; k < 4; ++k) {
    const double o = orient(q[k], q[(k + 1) % 4], p);
    pos = pos || o > 0;
    neg = neg || o < 0;
  }
  return !(pos && neg);
}

bool polygon_meets_quad(const Polygon& poly, const std::array<Vec2, 4>& q) {
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    for (std::size_t k = 0; k < 4; ++k) {
      if (segments_meet(a, b, q[k], q[(k + 1) % 4])) return true;
    }
  }
  // No boundaries cross: one holds the other, or they are apart.
  return quad_holds(q, poly[0]) || inside(poly, q[0]);
}

}  // namespace

ObstacleSet::ObstacleSet(std::vector<Polygon> polygons) : polys_(std::move(polygons)) {
  boxes_.reserve(polys_.size());
  for (const Polygon& p : polys_) boxes_.push_back(bounding_box(p));
}

bool ObstacleSet::overlaps(const std::array<Vec2, 4>& quad) const {
  const Box qb = quad_box(quad);
  for (std::size_t k = 0; k < polys_.size(); ++k) {
    if (boxes_meet(qb, boxes_[k]) && polygon_meets_quad(polys_[k], quad)) return true;
  }
  return false;
}

bool ObstacleSet::overlaps(const LinkFrame& link) const {
  // inner = base, tip, tip + h n, base + h n; outer the same with - h n: the link's rectangle
  // runs from inner's far side to outer's.
  return overlaps(std::array<Vec2, 4>{link.outer[3], link.outer[2], link.inner[2], link.inner[3]});
}

bool polygon_meets_disc(const Polygon& poly, Vec2 c, double r) {
  if (poly.empty()) return false;
  if (inside(poly, c)) return true;
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % n];
    const Vec2 ab = b - a;
    const double len2 = dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(dot(c - a, ab) / len2, 0.0, 1.0) : 0.0;
    if (norm(a + t * ab - c) <= r) return true;
  }
  return false;
}

}  // namespace grasp
