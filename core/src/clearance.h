#pragma once
// Private: a lower bound of the distance from any point to the object, for step control.

#include <vector>

#include "grasp/core/raster.h"

namespace grasp {

/// Chamfer (3-4) distance from every pixel of O's window plus a margin to the nearest pixel
/// holding object (or obstacle, when given: same lattice), turned into a conservative lower bound
/// of the Euclidean distance in mm.
class ClearanceMap {
 public:
  ClearanceMap(const ObjectImage& object, double margin_mm, const ObjectImage* obstacles = nullptr);
  /// Lower bound of the distance (mm) from p to the object or an obstacle within the map; the
  /// margin beyond the map.
  double at(Vec2 p) const;

 private:
  LatticeWindow w_;
  double res_ = 0;
  double inv_res_ = 0;
  double margin_mm_ = 0;
  std::vector<float> mm_;
};

}  // namespace grasp
