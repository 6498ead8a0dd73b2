#include "grasp/core/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace grasp {

Problem QualityParams::validate() const {
  const double v[3] = {s_ind, s_th, s_p};
  const char* names[3] = {"s_ind", "s_th", "s_p"};
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(v[k]) || v[k] <= 0 || v[k] > 10) {
      return Error{ErrorCode::kInvalidArgument,
                   std::string("quality.") + names[k] + " must be within (0, 10], got " +
                       std::to_string(v[k])};
    }
  }
  return std::nullopt;
}

double centrality(const HandModel& hand, int link, const std::optional<Contact>& c) {
  if (!c) return 0.0;
  const double l_half = 0.5 * hand.length(link);  // L_mid
  return 1.0 - std::min(1.0, c->l_mid_mm / l_half);
}

QualityTerms quality(const HandModel& hand, const std::array<double, kLinkCount>& joint_deg,
                     const Contacts& contacts, const QualityParams& params) {
  std::array<double, kLinkCount> c{};
  for (int n = 0; n < kLinkCount; ++n) c[static_cast<size_t>(n)] = centrality(hand, n, contacts[static_cast<size_t>(n)]);
  QualityTerms t;
  t.w[0] = c[0];                         // Eq. (2)
  t.w[1] = (c[1] + c[0]) / 2.0;          // Eq. (3)
  t.w[2] = (c[2] + c[1] + c[0]) / 3.0;   // Eq. (4)
  t.w[4] = c[4];                         // Eq. (7)
  t.w[5] = (c[4] + c[5]) / 2.0;          // Eq. (8)
  const double sum_index = t.w[0] * joint_deg[0] + t.w[1] * joint_deg[1] + t.w[2] * joint_deg[2];
  t.xi_index = std::tanh(params.s_ind * sum_index);  // Eq. (5)
  const double l_c4 = contacts[4] ? contacts[4]->length_mm : 0.0;
  const double l_c5 = contacts[5] ? contacts[5]->length_mm : 0.0;
  const double sum_thumb = t.w[4] * joint_deg[4] + t.w[5] * joint_deg[5];
  t.xi_thumb = std::tanh(params.s_th * sum_thumb + params.s_p * (l_c4 + l_c5));  // Eq. (6)
  t.q = t.xi_index * t.xi_thumb;  // Eq. (1)
  return t;
}

Contacts measure_contacts(const ObjectImage& object,
                          const std::array<LinkFrame, kLinkCount>& links) {
  Contacts out;
  const double res = object.resolution_mm;
  QuadSpans spans;
  for (int n = 0; n < kLinkCount; ++n) {
    const LinkFrame& f = links[static_cast<size_t>(n)];
    quad_spans(f.inner, res, spans);
    double wsum = 0, sx = 0, sy = 0, ss = 0, sss = 0;
    for (size_t r = 0; r < spans.lo.size(); ++r) {
      const int j = spans.j_begin + static_cast<int>(r);
      const double y = lattice_center(j, res);
      for (int i = spans.lo[r]; i <= spans.hi[r]; ++i) {
        const int v = object.at(i, j);
        if (v == 0) continue;
        const double x = lattice_center(i, res);
        wsum += v;
        sx += v * x;
        sy += v * y;
        const double s = dot(Vec2{x, y} - f.base, f.dir);
        ss += v * s;
        sss += v * s * s;
      }
    }
    if (wsum <= 0) continue;
    Contact c;
    c.center = {sx / wsum, sy / wsum};
    const double s_c = dot(c.center - f.base, f.dir);
    c.l_mid_mm = std::abs(s_c - 0.5 * f.length_mm);
    // Length of the uniform patch with the overlap's spread along the link: sqrt(12 var),
    // plus one pixel for the pixel's own width; continuous in the pose, unlike a pixel extent.
    const double mean = ss / wsum;
    const double var = std::max(0.0, sss / wsum - mean * mean);
    c.length_mm = std::min(f.length_mm, std::sqrt(12.0 * var + res * res));
    c.area_mm2 = wsum / kFull * res * res;
    out[static_cast<size_t>(n)] = c;
  }
  return out;
}

}  // namespace grasp
