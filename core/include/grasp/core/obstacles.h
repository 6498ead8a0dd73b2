#pragma once
/// Obstacles (our addition to the paper, docs/method.md): the other parts and fixtures around the
/// object. No strip of the hand may overlap one: in Algorithm 1 their pixels push a link out like
/// object pixels in its outer strip B_n and never count as contact, and a grasp that still
/// overlaps one (on the exact polygons) is infeasible.

#include <array>
#include <cstddef>
#include <vector>

#include "grasp/core/geometry.h"
#include "grasp/core/hand.h"
#include "grasp/core/raster.h"

namespace grasp {

/// Obstacle polygons in one frame, each with its bounding box, and exact overlap tests.
class ObstacleSet {
 public:
  ObstacleSet() = default;
  explicit ObstacleSet(std::vector<Polygon> polygons);
  bool empty() const { return polys_.empty(); }
  std::size_t size() const { return polys_.size(); }
  const std::vector<Polygon>& polygons() const { return polys_; }
  /// Whether some obstacle and the convex quad share a point (both closed).
  bool overlaps(const std::array<Vec2, 4>& quad) const;
  /// Whether some obstacle overlaps either strip of the link: the rectangle of its inner strip
  /// A_n and outer strip B_n together.
  bool overlaps(const LinkFrame& link) const;

 private:
  std::vector<Polygon> polys_;
  std::vector<Box> boxes_;
};

/// Whether the closed polygon and the closed disc share a point.
bool polygon_meets_disc(const Polygon& poly, Vec2 centre, double radius_mm);

/// Obstacles as the generator uses them, in the object frame: the exact polygons decide
/// feasibility; the raster of those within the hand's reach moves the links.
struct Obstacles {
  ObstacleSet polygons;
  ObjectImage image;  ///< rasterize_union of the obstacles near the object (may be empty)
};

}  // namespace grasp
