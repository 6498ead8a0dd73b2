// The fast overlap counter: each strip's pixels are counted line by line (rows or columns,
// whichever the strip crosses fewer of) with the lattice spans
// shared with the literal method, and the object pixels of a span come from per-row prefix sums
// of O, so a strip costs O(lines) instead of a pass over the whole image.

#include <algorithm>

#include "counters.h"

namespace grasp {
namespace {

class FastCounter final : public OverlapCounter {
 public:
  explicit FastCounter(const ObjectImage& object) : object_(object) {}

  void count(const std::array<LinkFrame, kLinkCount>& links, Histogram& h) const override {
    h.fill(0);
    const double res = object_.resolution_mm;
    for (int n = 0; n < kLinkCount; ++n) {
      const LinkFrame& f = links[static_cast<size_t>(n)];
      count_region(f.inner, res, h, label_inner(n));
      count_region(f.outer, res, h, label_outer(n));
    }
  }

  // The generator reads only the object pixels of each strip (H(L(A_n) + 1), H(L(B_n) + 1)):
  // only rows inside O's window are visited.
  void count_forces(const std::array<LinkFrame, kLinkCount>& links, Histogram& h) const override {
    h.fill(0);
    for (int n = 0; n < kLinkCount; ++n) {
      const LinkFrame& f = links[static_cast<size_t>(n)];
      h[static_cast<size_t>(label_inner(n) + 1)] = object_in(f.inner);
      h[static_cast<size_t>(label_outer(n) + 1)] = object_in(f.outer);
    }
  }

  bool outer_clear(const std::array<LinkFrame, kLinkCount>& links) const override {
    return std::all_of(links.begin(), links.end(),
                       [&](const LinkFrame& f) { return object_in(f.outer) == 0; });
  }

 private:
  /// Σ O over the pixels of quad, visiting only rows inside O's window and skipping blocks of
  /// lines whose bounding box holds no object.
  int64_t object_in(const std::array<Vec2, 4>& quad) const {
    const double res = object_.resolution_mm;
    const double inv = 1.0 / res;
    const int j0 = object_.window.j0, j1 = object_.window.j0 + object_.window.height - 1;
    const int i0 = object_.window.i0, i1 = object_.window.i0 + object_.window.width - 1;
    const double x0 = lattice_center(object_.window.i0, res);
    const double x1 = lattice_center(object_.window.i0 + object_.window.width - 1, res);
    const double y0 = lattice_center(object_.window.j0, res);
    const double y1 = lattice_center(object_.window.j0 + object_.window.height - 1, res);
    int64_t sum = 0;
    const auto [qx0, qx1] = std::minmax({quad[0].x, quad[1].x, quad[2].x, quad[3].x});
    if (qx1 < x0 || qx0 > x1) return sum;  // left or right of O's window
    const auto [qy0, qy1] = std::minmax({quad[0].y, quad[1].y, quad[2].y, quad[3].y});
    if (qy1 < y0 || qy0 > y1) return sum;                   // below or above it
    if (object_.box_empty(qx0, qx1, qy0, qy1)) return sum;  // no object near the strip
    for_each_run_skipping(
        quad, res,
        [&](int line, int lo, int hi, bool by_columns) {
          sum += by_columns ? object_.col_sum(line, lo, hi) : object_.row_sum(line, lo, hi);
        },
        [&](int a, int b, double lo_mm, double hi_mm, bool by_columns) {
          const int lo = first_at_or_above(lo_mm, res, inv);
          const int hi = last_at_or_below(hi_mm, res, inv);
          if (lo > hi) return true;
          return (by_columns ? object_.box_sum(a, b, lo, hi) : object_.box_sum(lo, hi, a, b)) == 0;
        },
        j0, j1, i0, i1);
    return sum;
  }

  void count_region(const std::array<Vec2, 4>& quad, double res, Histogram& h, int label) const {
    int64_t pixels = 0, inside = 0;
    for_each_run(quad, res, [&](int line, int lo, int hi, bool by_columns) {
      pixels += hi - lo + 1;
      inside += by_columns ? object_.col_sum(line, lo, hi) : object_.row_sum(line, lo, hi);
    });
    h[static_cast<size_t>(label)] = pixels * kFull - inside;
    h[static_cast<size_t>(label + 1)] = inside;
  }

  const ObjectImage& object_;
};

}  // namespace

std::unique_ptr<OverlapCounter> make_fast_counter(const ObjectImage& object) {
  return std::make_unique<FastCounter>(object);
}

}  // namespace grasp
