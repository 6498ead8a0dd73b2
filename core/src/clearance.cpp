#include "clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace grasp {

ClearanceMap::ClearanceMap(const ObjectImage& object, double margin_mm,
                           const ObjectImage* obstacles)
    : res_(object.resolution_mm), inv_res_(1.0 / object.resolution_mm), margin_mm_(margin_mm) {
  const int m = static_cast<int>(std::ceil(margin_mm / res_));
  const LatticeWindow& o = object.window;
  w_ = {o.i0 - m, o.j0 - m, o.width + 2 * m, o.height + 2 * m};
  const auto W = static_cast<size_t>(w_.width), H = static_cast<size_t>(w_.height);
  constexpr int kInf = std::numeric_limits<int>::max() / 2;
  // The map with a border of one pixel at kInf on every side, so the passes need no bounds
  // checks (a neighbour beyond the map never lowers a distance).
  const size_t P = W + 2;
  std::vector<int> d(P * (H + 2), kInf);
  const auto mark = [&](const ObjectImage& image) {
    const LatticeWindow& iw = image.window;
    const int i_lo = std::max(iw.i0, w_.i0), i_hi = std::min(iw.i0 + iw.width, w_.i0 + w_.width);
    const int j_lo = std::max(iw.j0, w_.j0), j_hi = std::min(iw.j0 + iw.height, w_.j0 + w_.height);
    for (int j = j_lo; j < j_hi; ++j) {
      const uint16_t* row =
          &image.value[static_cast<size_t>(j - iw.j0) * static_cast<size_t>(iw.width)];
      int* out = &d[static_cast<size_t>(j - w_.j0 + 1) * P + 1];
      for (int i = i_lo; i < i_hi; ++i) {
        if (row[i - iw.i0] != 0) out[i - w_.i0] = 0;
      }
    }
  };
  if (!object.value.empty()) mark(object);
  if (obstacles != nullptr && !obstacles->value.empty()) mark(*obstacles);
  for (size_t j = 1; j <= H; ++j) {
    int* row = &d[j * P];
    const int* up = row - P;
    for (size_t i = 1; i <= W; ++i) {
      row[i] = std::min({row[i], row[i - 1] + 3, up[i] + 3, up[i - 1] + 4, up[i + 1] + 4});
    }
  }
  for (size_t j = H; j >= 1; --j) {
    int* row = &d[j * P];
    const int* down = row + P;
    for (size_t i = W; i >= 1; --i) {
      row[i] = std::min({row[i], row[i + 1] + 3, down[i] + 3, down[i + 1] + 4, down[i - 1] + 4});
    }
  }
  // 3-4 chamfer overestimates the Euclidean distance by under 6 %; a point lies within
  // res / sqrt(2) of its pixel centre.
  mm_.resize(W * H);
  for (size_t j = 0; j < H; ++j) {
    for (size_t i = 0; i < W; ++i) {
      const int v = d[(j + 1) * P + i + 1];
      const double chamfer_mm = v >= kInf ? margin_mm : v / 3.0 * res_;
      mm_[j * W + i] = static_cast<float>(std::max(0.0, chamfer_mm / 1.06 - 0.75 * res_));
    }
  }
}

double ClearanceMap::at(Vec2 p) const {
  // Fast path: p / res estimated with a multiplication lies more than kLatticeSlack from a pixel
  // border on both axes, so rounding (a few ulps) cannot change its pixel, and it is the one
  // pixel the exact path below would read.
  {
    const double ex = p.x * inv_res_, ey = p.y * inv_res_;
    if (ex > -1e6 && ex < 1e6 && ey > -1e6 && ey < 1e6) {
      int i = static_cast<int>(ex), j = static_cast<int>(ey);  // truncation toward 0
      double dx = ex - i, dy = ey - j;                         // exact, (-1, 1)
      if (dx < 0) --i, dx += 1;
      if (dy < 0) --j, dy += 1;
      if (dx > kLatticeSlack && dx < 1 - kLatticeSlack && dy > kLatticeSlack &&
          dy < 1 - kLatticeSlack) {
        const auto u = static_cast<unsigned>(i - w_.i0), v = static_cast<unsigned>(j - w_.j0);
        if (u >= static_cast<unsigned>(w_.width) || v >= static_cast<unsigned>(w_.height)) {
          return margin_mm_;
        }
        return std::min(margin_mm_, static_cast<double>(
                                        mm_[static_cast<size_t>(v) * static_cast<size_t>(w_.width) +
                                            static_cast<size_t>(u)]));
      }
    }
  }
  // A point on a pixel border takes the smaller of both sides, so the lookup is symmetric under
  // half turns (pixel i faces pixel -1 - i).
  const double tx = p.x / res_, ty = p.y / res_;
  const double fx = std::floor(tx), fy = std::floor(ty);
  const int i1 = static_cast<int>(fx), j1 = static_cast<int>(fy);
  const int i0 = tx == fx ? i1 - 1 : i1, j0 = ty == fy ? j1 - 1 : j1;
  double best = margin_mm_;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      if (!w_.contains(i, j)) continue;
      best = std::min(best, static_cast<double>(
                                mm_[static_cast<size_t>(j - w_.j0) * static_cast<size_t>(w_.width) +
                                    static_cast<size_t>(i - w_.i0)]));
    }
  }
  return best;
}

}  // namespace grasp
