// Similar parts (docs/method.md): the centroid-distance signature and the outline alignment.

#include "grasp/core/shape_match.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace grasp {
namespace {

constexpr int kSignatureSamples = 128;  ///< arc-length samples of a signature
constexpr int kAlignSamples = 256;      ///< arc-length samples of an alignment
constexpr int kPeaks = 4;               ///< correlation peaks tried
constexpr int kIcpRounds = 6;
constexpr int kWindow = 10;  ///< segments searched either side of a sample's match

double deg(double r) {
  return r * (180.0 / std::numbers::pi);
}

/// n points equally spaced by arc length along the closed polygon, from vertex 0, in its
/// orientation made counter-clockwise. Empty when the polygon is degenerate.
std::vector<Vec2> resample(const Polygon& in, int n) {
  if (in.size() < 3 || !(std::abs(signed_area(in)) > 0)) return {};
  Polygon poly = in;
  if (signed_area(poly) < 0) std::reverse(poly.begin() + 1, poly.end());
  const std::size_t m = poly.size();
  double perimeter = 0;
  for (std::size_t k = 0; k < m; ++k) perimeter += norm(poly[(k + 1) % m] - poly[k]);
  if (!(perimeter > 0) || !std::isfinite(perimeter)) return {};
  std::vector<Vec2> out;
  out.reserve(static_cast<std::size_t>(n));
  const double step = perimeter / n;
  std::size_t edge = 0;
  double edge_start = 0;  // arc length at poly[edge]
  for (int k = 0; k < n; ++k) {
    const double s = k * step;
    double len = norm(poly[(edge + 1) % m] - poly[edge]);
    while (edge_start + len < s && edge + 1 < m) {
      edge_start += len;
      ++edge;
      len = norm(poly[(edge + 1) % m] - poly[edge]);
    }
    const double t = len > 0 ? std::clamp((s - edge_start) / len, 0.0, 1.0) : 0.0;
    out.push_back(poly[edge] + t * (poly[(edge + 1) % m] - poly[edge]));
  }
  return out;
}

Vec2 mean_of(const std::vector<Vec2>& p) {
  Vec2 c;
  for (const Vec2& v : p) c = c + v;
  return (1.0 / static_cast<double>(p.size())) * c;
}

std::vector<double> radii(const std::vector<Vec2>& p, Vec2 c) {
  std::vector<double> r(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) r[k] = norm(p[k] - c);
  return r;
}

/// The least-squares proper rigid motion taking b[k] onto a[k] (2-D Procrustes).
RigidMotion procrustes(const std::vector<Vec2>& b, const std::vector<Vec2>& a) {
  const Vec2 cb = mean_of(b), ca = mean_of(a);
  double sd = 0, sc = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Vec2 pb = b[k] - cb, pa = a[k] - ca;
    sd += dot(pb, pa);
    sc += cross(pb, pa);
  }
  RigidMotion m;
  m.rotation_deg = deg(std::atan2(sc, sd));
  m.translation = ca - rotate(cb, unit_deg(m.rotation_deg));
  return m;
}

/// The point of segment [p, q] closest to x.
Vec2 closest_on(Vec2 p, Vec2 q, Vec2 x) {
  const Vec2 d = q - p;
  const double len2 = dot(d, d);
  const double t = len2 > 0 ? std::clamp(dot(x - p, d) / len2, 0.0, 1.0) : 0.0;
  return p + t * d;
}

/// For each a[k], the closest point of the closed polyline b (from's frame, near the segment
/// match[k]) to a[k] taken back through m, searched within kWindow segments of it; match[k]
/// becomes the segment it lies on, for the next round.
std::vector<Vec2> closest_points(const std::vector<Vec2>& b, const std::vector<Vec2>& a,
                                 const RigidMotion& m, std::vector<int>& match) {
  const int n = static_cast<int>(b.size());
  const Vec2 back = unit_deg(-m.rotation_deg);
  std::vector<Vec2> out(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Vec2 x = rotate(a[k] - m.translation, back);
    double best = std::numeric_limits<double>::infinity();
    int best_j = match[k];
    int j = ((match[k] - kWindow) % n + n) % n;
    for (int d = -kWindow; d <= kWindow; ++d, j = j + 1 == n ? 0 : j + 1) {
      const Vec2 c = closest_on(b[static_cast<std::size_t>(j)],
                                b[static_cast<std::size_t>(j + 1 == n ? 0 : j + 1)], x);
      const double e = dot(c - x, c - x);  // squared: the same nearest, without a root
      if (e < best) {
        best = e;
        best_j = j;
        out[k] = c;
      }
    }
    match[k] = best_j;
  }
  return out;
}

/// The strongest kPeaks local maxima of the circular correlation of ra with rb shifted.
std::vector<int> correlation_peaks(const std::vector<double>& ra, const std::vector<double>& rb) {
  const int n = static_cast<int>(ra.size());
  double ma = 0, mb = 0;
  for (int k = 0; k < n; ++k) {
    ma += ra[static_cast<std::size_t>(k)];
    mb += rb[static_cast<std::size_t>(k)];
  }
  ma /= n;
  mb /= n;
  // The centred radii, rb's twice over so that a shift reads one run of it.
  std::vector<double> ca(static_cast<std::size_t>(n)), cb(2 * static_cast<std::size_t>(n));
  for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
    ca[k] = ra[k] - ma;
    cb[k] = cb[k + static_cast<std::size_t>(n)] = rb[k] - mb;
  }
  std::vector<double> c(static_cast<std::size_t>(n), 0.0);
  for (int s = 0; s < n; ++s) {
    const double* shifted = &cb[static_cast<std::size_t>(s)];
    double sum = 0;
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) sum += ca[k] * shifted[k];
    c[static_cast<std::size_t>(s)] = sum;
  }
  std::vector<int> peaks;
  for (int s = 0; s < n; ++s) {
    const double v = c[static_cast<std::size_t>(s)];
    if (v >= c[static_cast<std::size_t>((s + n - 1) % n)] &&
        v > c[static_cast<std::size_t>((s + 1) % n)]) {
      peaks.push_back(s);
    }
  }
  if (peaks.empty()) peaks.push_back(0);  // a circle: every shift alike
  std::sort(peaks.begin(), peaks.end(), [&](int x, int y) {
    return c[static_cast<std::size_t>(x)] > c[static_cast<std::size_t>(y)];
  });
  if (peaks.size() > static_cast<std::size_t>(kPeaks)) peaks.resize(kPeaks);
  return peaks;
}

ShapeAlignment align_at(const std::vector<Vec2>& b, const std::vector<Vec2>& a, int shift) {
  const int n = static_cast<int>(b.size());
  std::vector<Vec2> matched(a.size());
  std::vector<int> match(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    match[k] = (static_cast<int>(k) + shift) % n;
    matched[k] = b[static_cast<std::size_t>(match[k])];
  }
  RigidMotion m = procrustes(matched, a);
  for (int round = 0; round < kIcpRounds; ++round) {
    matched = closest_points(b, a, m, match);
    m = procrustes(matched, a);
  }
  matched = closest_points(b, a, m, match);
  ShapeAlignment out;
  out.motion = m;
  double sum = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double e = norm(m.apply(matched[k]) - a[k]);
    sum += e * e;
    out.max_mm = std::max(out.max_mm, e);
  }
  out.rms_mm = std::sqrt(sum / static_cast<double>(a.size()));
  return out;
}

}  // namespace

ShapeSignature shape_signature(const Polygon& contour) {
  ShapeSignature s;
  const std::vector<Vec2> p = resample(contour, kSignatureSamples);
  if (p.empty()) return s;
  const std::vector<double> r = radii(p, area_centroid(contour));
  s.area_mm2 = std::abs(signed_area(contour));
  const int n = kSignatureSamples;
  for (int k = 0; k < kSignatureHarmonics; ++k) {
    double re = 0, im = 0;
    for (int j = 0; j < n; ++j) {
      const double a = -2.0 * std::numbers::pi * k * j / n;
      re += r[static_cast<std::size_t>(j)] * std::cos(a);
      im += r[static_cast<std::size_t>(j)] * std::sin(a);
    }
    s.spectrum[static_cast<std::size_t>(k)] = std::hypot(re, im) / n;
  }
  return s;
}

double signature_distance(const ShapeSignature& a, const ShapeSignature& b) {
  if (!(a.area_mm2 > 0) || !(b.area_mm2 > 0) || !(a.spectrum[0] > 0)) {
    return std::numeric_limits<double>::infinity();
  }
  const double da = std::abs(a.area_mm2 - b.area_mm2) / std::max(a.area_mm2, b.area_mm2);
  double sum = 0;
  for (int k = 0; k < kSignatureHarmonics; ++k) {
    const double d =
        a.spectrum[static_cast<std::size_t>(k)] - b.spectrum[static_cast<std::size_t>(k)];
    sum += d * d;
  }
  const double out = std::max(da, std::sqrt(sum) / a.spectrum[0]);
  return std::isfinite(out) ? out : std::numeric_limits<double>::infinity();
}

std::optional<ShapeAlignment> align_outlines(const Polygon& from, const Polygon& to) {
  const std::vector<Vec2> b = resample(from, kAlignSamples);
  const std::vector<Vec2> a = resample(to, kAlignSamples);
  if (b.empty() || a.empty()) return std::nullopt;
  const std::vector<double> rb = radii(b, area_centroid(from));
  const std::vector<double> ra = radii(a, area_centroid(to));
  std::optional<ShapeAlignment> best;
  for (int shift : correlation_peaks(ra, rb)) {
    const ShapeAlignment al = align_at(b, a, shift);
    if (!std::isfinite(al.rms_mm)) continue;
    if (!best || al.rms_mm < best->rms_mm) best = al;
  }
  return best;
}

HandPose move_pose(const HandPose& pose, const RigidMotion& m) {
  HandPose out = pose;
  out.palm = m.apply(pose.palm);
  double a = std::fmod(pose.palm_angle_deg + m.rotation_deg, 360.0);
  if (a < 0) a += 360.0;
  out.palm_angle_deg = a;
  return out;
}

}  // namespace grasp
