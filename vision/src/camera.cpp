// Camera calibration: a homography from pixels to the work plane's mm (camera.h).
#include "grasp/vision/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/core.hpp>

namespace grasp::vision {
namespace {

double det3(const std::array<double, 9>& m) {
  return m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
         m[2] * (m[3] * m[7] - m[4] * m[6]);
}

double frobenius(const std::array<double, 9>& m) {
  double s = 0;
  for (double v : m) s += v * v;
  return std::sqrt(s);
}

std::array<double, 9> product(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> out{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += a[3 * r + k] * b[3 * k + c];
      out[3 * r + c] = s;
    }
  }
  return out;
}

std::array<Vec2, 4> corners(int width_px, int height_px) {
  const double w = width_px, h = height_px;
  return {Vec2{0, 0}, Vec2{w, 0}, Vec2{w, h}, Vec2{0, h}};
}

std::string text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

Vec2 Homography::apply(Vec2 p) const {
  const double w = weight(p);
  return {(h[0] * p.x + h[1] * p.y + h[2]) / w, (h[3] * p.x + h[4] * p.y + h[5]) / w};
}

Homography normalised(const Homography& m, Vec2 at) {
  double scale = m.h[8];
  if (scale == 0) {
    for (double v : m.h) {
      if (std::abs(v) > std::abs(scale)) scale = v;
    }
  }
  Homography out = m;
  if (scale == 0) return out;
  double k = 1 / std::abs(scale);
  if (m.weight(at) < 0) k = -k;
  for (double& v : out.h) v *= k;
  return out;
}

Homography inverse(const Homography& m) {
  const auto& a = m.h;
  const std::array<double, 9> adj = {
      a[4] * a[8] - a[5] * a[7], a[2] * a[7] - a[1] * a[8], a[1] * a[5] - a[2] * a[4],
      a[5] * a[6] - a[3] * a[8], a[0] * a[8] - a[2] * a[6], a[2] * a[3] - a[0] * a[5],
      a[3] * a[7] - a[4] * a[6], a[1] * a[6] - a[0] * a[7], a[0] * a[4] - a[1] * a[3]};
  const double d = det3(a);
  Homography out;
  for (int i = 0; i < 9; ++i) out.h[i] = adj[i] / d;
  return out;
}

Homography square_on(double pixels_per_mm, Vec2 origin_px, double rotation_deg) {
  const Vec2 cs = unit_deg(rotation_deg);
  const double k = 1 / pixels_per_mm;
  // R(-θ) diag(1, -1) = [[c, -s], [-s, -c]] / pixels_per_mm, applied to px - origin.
  const double a = cs.x * k, b = -cs.y * k, c = -cs.y * k, d = -cs.x * k;
  return {{a, b, -(a * origin_px.x + b * origin_px.y), c, d, -(c * origin_px.x + d * origin_px.y),
           0, 0, 1}};
}

std::optional<std::string> matrix_fault(const Homography& m) {
  for (double v : m.h) {
    if (!std::isfinite(v)) return "every entry must be a finite number";
  }
  const double f = frobenius(m.h);
  if (!std::isfinite(f * f * f)) return "its entries are too large (scale the matrix down)";
  if (!(f > 0) || !(std::abs(det3(m.h)) > 1e-12 * f * f * f)) {
    return "the matrix is singular (its determinant is 0 relative to its size): it maps the "
           "picture onto a line or a point";
  }
  return std::nullopt;
}

double normalised_condition(const Homography& m, int width_px, int height_px) {
  const Vec2 centre{0.5 * width_px, 0.5 * height_px};
  const Homography hn = normalised(m, centre);
  const double w0 = hn.weight(centre);
  if (!(w0 > 0)) return std::numeric_limits<double>::infinity();
  const double s_px = 0.5 * std::max(width_px, height_px);
  Vec2 c_mm{0, 0};
  std::array<Vec2, 4> q{};
  const auto cs = corners(width_px, height_px);
  for (std::size_t i = 0; i < 4; ++i) {
    q[i] = hn.apply(cs[i]);
    c_mm = c_mm + 0.25 * q[i];
  }
  double spread_mm = 0, spread_px = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    spread_mm += 0.25 * norm(q[i] - c_mm);
    spread_px += 0.25 * norm(cs[i] - centre);
  }
  const double s_mm = spread_mm * s_px / spread_px;
  if (!(s_mm > 0) || !std::isfinite(s_mm)) return std::numeric_limits<double>::infinity();
  const std::array<double, 9> t_px = {s_px, 0, centre.x, 0, s_px, centre.y, 0, 0, 1};
  const std::array<double, 9> t_mm_inv = {
      1 / s_mm, 0, -c_mm.x / s_mm, 0, 1 / s_mm, -c_mm.y / s_mm, 0, 0, 1};
  const std::array<double, 9> n = product(t_mm_inv, product(hn.h, t_px));
  cv::Matx33d mat;
  for (int i = 0; i < 9; ++i) mat.val[i] = n[i] / w0;
  cv::Matx31d sv;
  cv::SVD::compute(mat, sv, cv::SVD::NO_UV);
  if (!(sv(2) > 0)) return std::numeric_limits<double>::infinity();
  return sv(0) / sv(2);
}

std::optional<std::string> homography_fault(const Homography& m, int width_px, int height_px) {
  if (auto fault = matrix_fault(m)) return fault;
  const Vec2 centre{0.5 * width_px, 0.5 * height_px};
  const Homography hn = normalised(m, centre);
  double lo = hn.weight(centre), hi = lo;
  for (const Vec2& c : corners(width_px, height_px)) {
    lo = std::min(lo, hn.weight(c));
    hi = std::max(hi, hn.weight(c));
  }
  if (!(lo > 0)) {
    return "its horizon (h31 x + h32 y + h33 = 0) crosses the " + std::to_string(width_px) + " x " +
           std::to_string(height_px) +
           " px picture: part of it would map behind the camera; check the matrix maps pixels "
           "to mm (not mm to pixels)";
  }
  if (hi / lo > kMaxForeshortening) {
    return "its scale changes by " + text(hi / lo) + " x across the picture (at most " +
           text(kMaxForeshortening) + " x): the camera looks at the plane too obliquely";
  }
  const double kappa = normalised_condition(m, width_px, height_px);
  if (!(kappa <= kMaxHomographyCondition)) {
    return "it is badly conditioned over the picture: condition number " + text(kappa) +
           " of the normalised matrix (at most " + text(kMaxHomographyCondition) +
           "); check the calibration points";
  }
  return std::nullopt;
}

double pixels_per_mm_at(const Homography& m, Vec2 p) {
  const double w = m.weight(p);
  return 1 / std::sqrt(std::abs(det3(m.h) / (w * w * w)));
}

}  // namespace grasp::vision
