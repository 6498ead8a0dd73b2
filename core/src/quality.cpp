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
      return Error{ErrorCode::kInvalidArgument, std::string("quality.") + names[k] +
                                                    " must be within (0, 10], got " +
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
  for (int n = 0; n < kLinkCount; ++n)
    c[static_cast<size_t>(n)] = centrality(hand, n, contacts[static_cast<size_t>(n)]);
  QualityTerms t;
  t.w[0] = c[0];                        // Eq. (2)
  t.w[1] = (c[1] + c[0]) / 2.0;         // Eq. (3)
  t.w[2] = (c[2] + c[1] + c[0]) / 3.0;  // Eq. (4)
  t.w[4] = c[4];                        // Eq. (7)
  t.w[5] = (c[4] + c[5]) / 2.0;         // Eq. (8)
  const double sum_index = t.w[0] * joint_deg[0] + t.w[1] * joint_deg[1] + t.w[2] * joint_deg[2];
  t.xi_index = std::tanh(params.s_ind * sum_index);  // Eq. (5)
  const double l_c4 = contacts[4] ? contacts[4]->length_mm : 0.0;
  const double l_c5 = contacts[5] ? contacts[5]->length_mm : 0.0;
  const double sum_thumb = t.w[4] * joint_deg[4] + t.w[5] * joint_deg[5];
  t.xi_thumb = std::tanh(params.s_th * sum_thumb + params.s_p * (l_c4 + l_c5));  // Eq. (6)
  t.q = t.xi_index * t.xi_thumb;                                                 // Eq. (1)
  return t;
}

namespace {

/// Coverage-weighted moments of the object under a strip, in exact integers of the doubled
/// lattice (pixel centre i maps to X = 2i + 1, i.e. x = X res / 2), so that the sums do not
/// depend on the order in which pixels are visited: symmetric poses give identical contacts.
struct Moments {
  int64_t w = 0, x = 0, y = 0, xx = 0, yy = 0, xy = 0;
  void add(int64_t v, int64_t X, int64_t Y) {
    w += v;
    x += v * X;
    y += v * Y;
    xx += v * X * X;
    yy += v * Y * Y;
    xy += v * X * Y;
  }
};

Moments strip_moments(const ObjectImage& object, const std::array<Vec2, 4>& quad) {
  Moments m;
  for_each_span(quad, object.resolution_mm, [&](int j, int lo, int hi) {
    for (int i = lo; i <= hi; ++i) {
      const int v = object.at(i, j);
      if (v != 0) m.add(v, 2 * int64_t{i} + 1, 2 * int64_t{j} + 1);
    }
  });
  return m;
}

}  // namespace

Contacts measure_contacts(const ObjectImage& object,
                          const std::array<LinkFrame, kLinkCount>& links) {
  Contacts out;
  const double res = object.resolution_mm;
  const double half = 0.5 * res;
  for (int n = 0; n < kLinkCount; ++n) {
    const LinkFrame& f = links[static_cast<size_t>(n)];
    const Moments m = strip_moments(object, f.inner);
    if (m.w == 0) continue;
    const double w = static_cast<double>(m.w);
    Contact c;
    c.center = {half * static_cast<double>(m.x) / w, half * static_cast<double>(m.y) / w};
    const double s_c = dot(c.center - f.base, f.dir);
    c.l_mid_mm = std::abs(s_c - 0.5 * f.length_mm);
    // Spread along the link: dir' Cov dir from the exact second moments.
    const double mx = static_cast<double>(m.x) / w, my = static_cast<double>(m.y) / w;
    const double cxx = static_cast<double>(m.xx) / w - mx * mx;
    const double cyy = static_cast<double>(m.yy) / w - my * my;
    const double cxy = static_cast<double>(m.xy) / w - mx * my;
    const double var = std::max(
        0.0, half * half *
                 (f.dir.x * f.dir.x * cxx + 2 * f.dir.x * f.dir.y * cxy + f.dir.y * f.dir.y * cyy));
    // Length of the uniform patch with that spread, sqrt(12 var), plus the width of one
    // pixel: continuous in the pose, unlike a pixel extent.
    c.length_mm = std::min(f.length_mm, std::sqrt(12.0 * var + res * res));
    c.area_mm2 = w / kFull * res * res;
    out[static_cast<size_t>(n)] = c;
  }
  return out;
}

}  // namespace grasp
