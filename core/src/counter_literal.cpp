// The literal overlap counter of section 3.1: the object image O and the mask image M cover
// the same canvas (the object centred, room for the hand at any approach angle). Every call
// draws M, adds it to O and takes the histogram of the sum over the whole canvas.
//
// Deviation (docs/method.md): neighbouring strips overlap near joints, so a pixel of M holds the
// set of regions covering it (one bit per region) rather than a single label; the histogram adds
// the pixel to the bin of every region in its set.

#include <vector>

#include "counters.h"

namespace grasp {
namespace {

class LiteralCounter final : public OverlapCounter {
 public:
  LiteralCounter(const ObjectImage& object, double canvas_half_mm) {
    res_ = object.resolution_mm;
    const int n = static_cast<int>(std::ceil(canvas_half_mm / res_)) + 1;
    canvas_ = {-n, -n, 2 * n, 2 * n};
    o_.assign(static_cast<size_t>(canvas_.width) * static_cast<size_t>(canvas_.height), 0);
    for (int j = canvas_.j0; j < canvas_.j0 + canvas_.height; ++j) {
      for (int i = canvas_.i0; i < canvas_.i0 + canvas_.width; ++i) {
        o_[index(i, j)] = static_cast<uint16_t>(object.at(i, j));
      }
    }
  }

  void count(const std::array<LinkFrame, kLinkCount>& links, Histogram& h) const override {
    thread_local std::vector<uint16_t> m;
    m.assign(o_.size(), 0);  // Generate M(r, c)
    for (int n = 0; n < kLinkCount; ++n) {
      paint(links[static_cast<size_t>(n)].inner, static_cast<uint16_t>(1u << (2 * n)), m);
      paint(links[static_cast<size_t>(n)].outer, static_cast<uint16_t>(1u << (2 * n + 1)), m);
    }
    h.fill(0);  // OM = O + M, then its histogram
    for (size_t p = 0; p < m.size(); ++p) {
      const uint32_t regions = m[p];
      if (regions == 0) continue;
      const int o = o_[p];
      for (int bit = 0; bit < 2 * kLinkCount; ++bit) {
        if (!(regions & (1u << bit))) continue;
        const int label = (bit % 2 == 0) ? label_inner(bit / 2) : label_outer(bit / 2);
        h[static_cast<size_t>(label)] += kFull - o;
        h[static_cast<size_t>(label + 1)] += o;
      }
    }
  }

 private:
  size_t index(int i, int j) const {
    return static_cast<size_t>(j - canvas_.j0) * static_cast<size_t>(canvas_.width) +
           static_cast<size_t>(i - canvas_.i0);
  }
  void paint(const std::array<Vec2, 4>& quad, uint16_t bit, std::vector<uint16_t>& m) const {
    for_each_run(quad, res_, [&](int line, int lo, int hi, bool by_columns) {
      const LatticeWindow& c = canvas_;
      if (by_columns) {
        if (line < c.i0 || line >= c.i0 + c.width) return;
        for (int j = std::max(lo, c.j0); j <= std::min(hi, c.j0 + c.height - 1); ++j)
          m[index(line, j)] |= bit;
      } else {
        if (line < c.j0 || line >= c.j0 + c.height) return;
        for (int i = std::max(lo, c.i0); i <= std::min(hi, c.i0 + c.width - 1); ++i)
          m[index(i, line)] |= bit;
      }
    });
  }

  double res_ = 0;
  LatticeWindow canvas_;
  std::vector<uint16_t> o_;
};

}  // namespace

std::unique_ptr<OverlapCounter> make_literal_counter(const ObjectImage& object,
                                                     double canvas_half_mm) {
  return std::make_unique<LiteralCounter>(object, canvas_half_mm);
}

std::unique_ptr<OverlapCounter> make_counter(Implementation impl, const ObjectImage& object,
                                             double canvas_half_mm) {
  if (impl == Implementation::kLiteral) return make_literal_counter(object, canvas_half_mm);
  return make_fast_counter(object);
}

const char* implementation_name(Implementation impl) {
  return impl == Implementation::kLiteral ? "literal" : "fast";
}

}  // namespace grasp
