// The fast overlap counter: each strip's pixels are counted row by row with the lattice spans
// shared with the literal method, and the object pixels of a span come from per-row prefix sums
// of O, so a strip costs O(rows) instead of a pass over the whole image.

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

 private:
  void count_region(const std::array<Vec2, 4>& quad, double res, Histogram& h, int label) const {
    int64_t pixels = 0, inside = 0;
    for_each_span(quad, res, [&](int j, int lo, int hi) {
      pixels += hi - lo + 1;
      inside += object_.row_sum(j, lo, hi);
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
