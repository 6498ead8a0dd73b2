#include "clearance.h"

#include <algorithm>
#include <cmath>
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
  std::vector<int> d(W * H, kInf);
  for (size_t j = 0; j < H; ++j) {
    for (size_t i = 0; i < W; ++i) {
      const int ii = w_.i0 + static_cast<int>(i), jj = w_.j0 + static_cast<int>(j);
      if (object.at(ii, jj) != 0 || (obstacles != nullptr && obstacles->at(ii, jj) != 0))
        d[j * W + i] = 0;
    }
  }
  auto relax = [&](size_t at, long di, long dj, int cost, size_t i, size_t j) {
    const long ni = static_cast<long>(i) + di, nj = static_cast<long>(j) + dj;
    if (ni < 0 || nj < 0 || ni >= static_cast<long>(W) || nj >= static_cast<long>(H)) return;
    d[at] = std::min(d[at], d[static_cast<size_t>(nj) * W + static_cast<size_t>(ni)] + cost);
  };
  for (size_t j = 0; j < H; ++j) {
    for (size_t i = 0; i < W; ++i) {
      const size_t at = j * W + i;
      relax(at, -1, 0, 3, i, j);
      relax(at, 0, -1, 3, i, j);
      relax(at, -1, -1, 4, i, j);
      relax(at, 1, -1, 4, i, j);
    }
  }
  for (size_t jj = H; jj-- > 0;) {
    for (size_t ii = W; ii-- > 0;) {
      const size_t at = jj * W + ii;
      relax(at, 1, 0, 3, ii, jj);
      relax(at, 0, 1, 3, ii, jj);
      relax(at, 1, 1, 4, ii, jj);
      relax(at, -1, 1, 4, ii, jj);
    }
  }
  // 3-4 chamfer overestimates the Euclidean distance by under 6 %; a point lies within
  // res / sqrt(2) of its pixel centre.
  mm_.resize(d.size());
  for (size_t k = 0; k < d.size(); ++k) {
    const double chamfer_mm = d[k] >= kInf ? margin_mm : d[k] / 3.0 * res_;
    mm_[k] = static_cast<float>(std::max(0.0, chamfer_mm / 1.06 - 0.75 * res_));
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
