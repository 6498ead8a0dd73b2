#include "subpixel_outline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <unordered_map>

#include "grasp/api/simple_polygon.h"

namespace grasp::vision::detail {
namespace {

double area_of(const Polygon& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k) a += cross(p[k], p[(k + 1) % p.size()]);
  return 0.5 * a;
}

/// The closed polygon resampled every `step` px of arclength.
Polygon resample(const Polygon& p, double step) {
  Polygon out;
  const std::size_t n = p.size();
  double carry = 0;  // arclength from the last sample to the start of the current edge
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % n];
    const double len = norm(b - a);
    double t = carry == 0 ? 0.0 : step - carry;
    for (; t < len; t += step) out.push_back(a + (t / len) * (b - a));
    carry = len - (t - step);
    if (carry >= step) carry = 0;
  }
  return out;
}

double direction(Vec2 a, Vec2 b) {
  return std::atan2(b.y - a.y, b.x - a.x);
}

double turn(double from, double to) {
  double d = to - from;
  while (d > M_PI) d -= 2 * M_PI;
  while (d < -M_PI) d += 2 * M_PI;
  return std::abs(d);
}

/// A least-squares line through points: a point on it and its unit direction; false when the
/// points are not close to a line (rms distance over kStraightPx).
bool fit_line(const std::vector<Vec2>& pts, Vec2& at, Vec2& dir) {
  if (pts.size() < 4) return false;
  Vec2 m{0, 0};
  for (const Vec2& p : pts) m = m + p;
  m = (1.0 / static_cast<double>(pts.size())) * m;
  double xx = 0, yy = 0, xy = 0;
  for (const Vec2& p : pts) {
    const Vec2 d = p - m;
    xx += d.x * d.x;
    yy += d.y * d.y;
    xy += d.x * d.y;
  }
  const double angle = 0.5 * std::atan2(2 * xy, xx - yy);
  dir = {std::cos(angle), std::sin(angle)};
  double off = 0;
  for (const Vec2& p : pts) off += std::pow(cross(dir, p - m), 2);
  at = m;
  constexpr double kStraightPx = 0.35;
  return std::sqrt(off / static_cast<double>(pts.size())) <= kStraightPx;
}

}  // namespace

Vec2 sharp_corner(const Polygon& q, int i, double step, Polygon* edges) {
  const int n = static_cast<int>(q.size());
  auto at = [&](int k) { return q[static_cast<std::size_t>(((k % n) + n) % n)]; };
  // The edges beside a corner, 4 to 8 px away (beyond the blur), extended to where they meet.
  const int near = static_cast<int>(std::lround(4.0 / step)),
            far = static_cast<int>(std::lround(8.0 / step));
  std::vector<Vec2> before, after;
  for (int k = near; k <= far; ++k) {
    before.push_back(at(i - k));
    after.push_back(at(i + k));
  }
  Vec2 a, da, b, db;
  if (!fit_line(before, a, da) || !fit_line(after, b, db)) return at(i);
  const double den = cross(da, db);
  if (std::abs(den) < std::sin(kCornerDeg * M_PI / 180.0)) return at(i);
  const Vec2 x = a + (cross(b - a, db) / den) * da;
  if (norm(x - at(i)) > 3.0) return at(i);
  if (edges != nullptr) {  // the samples up to 8 px on either side, put onto their edge's line
    auto onto = [](Vec2 p, Vec2 o, Vec2 d) { return o + dot(p - o, d) * d; };
    for (int k = 1; k <= far; ++k) {
      Vec2& p = (*edges)[static_cast<std::size_t>(((i - k) % n + n) % n)];
      p = onto(p, a, da);
      Vec2& r = (*edges)[static_cast<std::size_t>(((i + k) % n + n) % n)];
      r = onto(r, b, db);
    }
  }
  return x;
}

Polygon smooth_outline(const Polygon& loop, bool sharpen) {
  const double step = 0.5;  // px
  const Polygon q = resample(loop, step);
  const int n = static_cast<int>(q.size());
  if (n < 16) return loop;
  auto at = [&](int i) { return q[static_cast<std::size_t>(((i % n) + n) % n)]; };
  // Corners: the direction over the 3 px before a sample and the 3 px after it differ by more
  // than kCornerDeg; the sharpest sample of each run of them is kept as a vertex.
  const int k = static_cast<int>(std::lround(3.0 / step));
  std::vector<double> turning(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    turning[static_cast<std::size_t>(i)] =
        turn(direction(at(i - k), at(i)), direction(at(i), at(i + k)));
  }
  const double corner = kCornerDeg * M_PI / 180.0;
  std::vector<bool> fixed(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    const double t = turning[static_cast<std::size_t>(i)];
    if (t < corner) continue;
    bool peak = true;
    for (int j = -k; j <= k && peak; ++j) {
      const double u = turning[static_cast<std::size_t>(((i + j) % n + n) % n)];
      if (u > t || (u == t && j < 0)) peak = j == 0;
    }
    if (peak) fixed[static_cast<std::size_t>(i)] = true;
  }
  // Gaussian smoothing along the outline, within each arc between corners.
  const double sigma = kOutlineSmoothingPx / step;
  const int reach = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> tap(static_cast<std::size_t>(reach) + 1);  // the weight j samples away
  for (int j = 0; j <= reach; ++j) {
    tap[static_cast<std::size_t>(j)] = std::exp(-0.5 * (j / sigma) * (j / sigma));
  }
  Polygon out;
  out.reserve(q.size());
  for (int i = 0; i < n; ++i) {
    if (fixed[static_cast<std::size_t>(i)]) {
      out.push_back(q[static_cast<std::size_t>(i)]);
      continue;
    }
    Vec2 sum{0, 0};
    double weight = 0;
    for (int dir : {-1, 1}) {
      for (int j = dir > 0 ? 0 : 1; j <= reach; ++j) {
        const int m = i + dir * j;
        if (j > 0 && fixed[static_cast<std::size_t>(((m % n) + n) % n)]) break;
        const double w = tap[static_cast<std::size_t>(j)];
        sum = sum + w * at(m);
        weight += w;
      }
    }
    out.push_back((1.0 / weight) * sum);
  }
  for (int i = 0; i < n; ++i) {
    if (sharpen && fixed[static_cast<std::size_t>(i)]) {
      out[static_cast<std::size_t>(i)] = sharp_corner(q, i, step, &out);
    }
  }
  return out;
}

Polygon simplify(const Polygon& closed, double tolerance) {
  const std::size_t n = closed.size();
  if (n < 4) return closed;
  // Split the loop at its first vertex and the vertex farthest from it; Douglas-Peucker each half.
  std::size_t far = 0;
  double best = -1;
  for (std::size_t k = 1; k < n; ++k) {
    const double d = norm(closed[k] - closed[0]);
    if (d > best) {
      best = d;
      far = k;
    }
  }
  std::vector<bool> keep(n, false);
  keep[0] = keep[far] = true;
  std::vector<std::pair<std::size_t, std::size_t>> todo = {{0, far}, {far, n}};
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    const Vec2 pa = closed[a], pb = closed[b % n];
    const Vec2 d = pb - pa;
    const double len = norm(d);
    std::size_t worst = a;
    double dist = 0;
    for (std::size_t k = a + 1; k < b; ++k) {
      const double e = len > 0 ? std::abs(cross(d, closed[k] - pa)) / len : norm(closed[k] - pa);
      if (e > dist) {
        dist = e;
        worst = k;
      }
    }
    if (dist > tolerance) {
      keep[worst] = true;
      todo.emplace_back(a, worst);
      todo.emplace_back(worst, b);
    }
  }
  Polygon kept;
  for (std::size_t k = 0; k < n; ++k) {
    if (keep[k]) kept.push_back(closed[k]);
  }
  // The split vertex itself may lie on a straight run: drop it when its neighbours' chord passes
  // within the tolerance.
  Polygon out;
  const std::size_t m = kept.size();
  for (std::size_t k = 0; k < m; ++k) {
    const Vec2 a = kept[(k + m - 1) % m], b = kept[(k + 1) % m];
    const double len = norm(b - a);
    if (m > 3 && len > 0 && std::abs(cross(b - a, kept[k] - a)) / len <= tolerance &&
        dot(kept[k] - a, b - a) > 0 && dot(kept[k] - b, a - b) > 0) {
      continue;
    }
    out.push_back(kept[k]);
  }
  return out.size() >= 3 ? out : kept;
}

std::vector<Polygon> iso_lines(const cv::Mat& field, float level) {
  CV_Assert(field.type() == CV_32F);
  const int w = field.cols, h = field.rows;
  float outside = level - 1.0f;  // below the level, as far below as the field goes
  for (int r = 0; r < h; ++r) {
    const float* row = field.ptr<float>(r);
    for (int c = 0; c < w; ++c) outside = std::min(outside, level - std::abs(row[c] - level));
  }
  auto value = [&](int c, int r) {
    return c < 0 || r < 0 || c >= w || r >= h ? outside : field.at<float>(r, c);
  };
  // Nodes (c, r) for c in [-1, w], r in [-1, h]; edge ids: horizontal (c, r)-(c+1, r) even,
  // vertical (c, r)-(c, r+1) odd.
  const std::int64_t nw = w + 2;
  auto node = [&](int c, int r) { return (std::int64_t{r} + 1) * nw + (c + 1); };
  std::unordered_map<std::int64_t, std::int64_t> next;
  std::unordered_map<std::int64_t, Vec2> point;
  struct Crossing {
    std::int64_t id;
    bool entry;
  };
  for (int r = -1; r < h; ++r) {
    for (int c = -1; c < w; ++c) {
      const std::array<std::array<int, 2>, 4> corner = {
          {{c, r}, {c + 1, r}, {c + 1, r + 1}, {c, r + 1}}};
      std::array<float, 4> v;
      int inside = 0;
      for (int k = 0; k < 4; ++k) {
        v[static_cast<std::size_t>(k)] =
            value(corner[static_cast<std::size_t>(k)][0], corner[static_cast<std::size_t>(k)][1]);
        inside += v[static_cast<std::size_t>(k)] > level;
      }
      if (inside == 0 || inside == 4) continue;
      // The cell's edges in order around it: top, right, bottom, left.
      const std::array<std::int64_t, 4> edge = {2 * node(c, r), 2 * node(c + 1, r) + 1,
                                                2 * node(c, r + 1), 2 * node(c, r) + 1};
      std::array<Crossing, 4> found{};
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        const auto a = static_cast<std::size_t>(k), b = static_cast<std::size_t>((k + 1) % 4);
        const bool in_a = v[a] > level, in_b = v[b] > level;
        if (in_a == in_b) continue;
        const std::int64_t id = edge[a];
        if (point.find(id) == point.end()) {
          const double t = (level - v[a]) / static_cast<double>(v[b] - v[a]);
          const Vec2 pa{corner[a][0] + 0.5, corner[a][1] + 0.5};
          const Vec2 pb{corner[b][0] + 0.5, corner[b][1] + 0.5};
          point[id] = pa + t * (pb - pa);
        }
        found[static_cast<std::size_t>(n++)] = {id, !in_a && in_b};
      }
      if (n == 2) {
        const Crossing& e = found[0].entry ? found[0] : found[1];
        const Crossing& x = found[0].entry ? found[1] : found[0];
        next[e.id] = x.id;
      } else if (n == 4) {
        const int s = found[0].entry ? 0 : 1;  // e1, x1, e2, x2 around the cell
        const auto at = [&](int k) { return found[static_cast<std::size_t>((s + k) % 4)].id; };
        const bool centre_in = (v[0] + v[1] + v[2] + v[3]) / 4.0f > level;
        if (centre_in) {
          next[at(2)] = at(1);
          next[at(0)] = at(3);
        } else {
          next[at(0)] = at(1);
          next[at(2)] = at(3);
        }
      }
    }
  }
  std::vector<std::int64_t> starts;
  starts.reserve(next.size());
  for (const auto& [from, to] : next) starts.push_back(from);
  std::sort(starts.begin(), starts.end());
  std::unordered_map<std::int64_t, bool> seen;
  std::vector<Polygon> out;
  for (std::int64_t s : starts) {
    if (seen[s]) continue;
    Polygon loop;
    std::int64_t id = s;
    while (!seen[id]) {
      seen[id] = true;
      loop.push_back(point.at(id));
      const auto it = next.find(id);
      if (it == next.end()) break;
      id = it->second;
    }
    if (loop.size() >= 3) out.push_back(std::move(loop));
  }
  return out;
}

std::optional<Polygon> subpixel_outline(const cv::Mat& gray, const cv::Mat& objects,
                                        const std::vector<cv::Point>& contour, bool light,
                                        std::optional<double> level) {
  const int margin = static_cast<int>(std::ceil(3 * kOutlineSigmaPx)) + 2;
  const cv::Rect box = cv::boundingRect(contour);
  const cv::Rect roi =
      cv::Rect(box.x - margin, box.y - margin, box.width + 2 * margin, box.height + 2 * margin) &
      cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat g;
  gray(roi).convertTo(g, CV_32F);
  const cv::Mat obj = objects(roi);
  cv::Mat in = cv::Mat::zeros(roi.size(), CV_8U);
  cv::drawContours(in, std::vector<std::vector<cv::Point>>{contour}, 0, cv::Scalar(255), cv::FILLED,
                   cv::LINE_8, cv::noArray(), 0, cv::Point(-roi.x, -roi.y));
  cv::Mat band, around;
  cv::dilate(in, band, cv::Mat(), cv::Point(-1, -1), margin - 1);
  cv::bitwise_and(band, ~obj, around);
  cv::Mat solid;
  cv::bitwise_and(in, obj, solid);
  const double object_mean =
      cv::countNonZero(solid) > 0 ? cv::mean(g, solid)[0] : (light ? 255.0 : 0.0);
  const double background_mean =
      cv::countNonZero(around) > 0 ? cv::mean(g, around)[0] : (light ? 0.0 : 255.0);
  const double edge = level ? *level : 0.5 * (object_mean + background_mean);
  // f > 0 on the object's side of the edge. Holes count as object, other objects and the
  // picture away from the region as background.
  cv::Mat f(g.size(), CV_32F);
  const double sign = light ? 1.0 : -1.0;
  for (int r = 0; r < g.rows; ++r) {
    const float* src = g.ptr<float>(r);
    const std::uint8_t* b = band.ptr<std::uint8_t>(r);
    const std::uint8_t* o = obj.ptr<std::uint8_t>(r);
    const std::uint8_t* i = in.ptr<std::uint8_t>(r);
    float* dst = f.ptr<float>(r);
    for (int c = 0; c < g.cols; ++c) {
      double v = src[c];
      if (i[c] != 0 && o[c] == 0) {
        v = object_mean;
      } else if (b[c] == 0 || (i[c] == 0 && o[c] != 0)) {
        v = background_mean;
      }
      dst[c] = static_cast<float>(sign * (v - edge));
    }
  }
  cv::GaussianBlur(f, f, cv::Size(0, 0), kOutlineSigmaPx, kOutlineSigmaPx, cv::BORDER_REPLICATE);
  const std::vector<Polygon> loops = iso_lines(f, 0.0f);
  const Polygon* outer = nullptr;
  double largest = 0;
  for (const Polygon& p : loops) {
    const double a = std::abs(area_of(p));
    if (a > largest) {
      largest = a;
      outer = &p;
    }
  }
  if (outer == nullptr || largest < 1.0) return std::nullopt;
  // Smoothing or sharpening a corner can fold a thin part of the outline onto itself: each step
  // is kept only when the outline stays simple (the raw iso-line of one region always is).
  const auto finish = [&](const Polygon& line) -> std::optional<Polygon> {
    Polygon out = simplify(line, kOutlineTolerancePx);
    for (Vec2& p : out) {
      p = {std::clamp(p.x + roi.x, 0.0, static_cast<double>(gray.cols)),
           std::clamp(p.y + roi.y, 0.0, static_cast<double>(gray.rows))};
    }
    if (out.size() < 3 || std::abs(area_of(out)) < 1.0 || !api::detail::is_simple_polygon(out)) {
      return std::nullopt;
    }
    return out;
  };
  if (auto out = finish(smooth_outline(*outer, true))) return out;
  if (auto out = finish(smooth_outline(*outer, false))) return out;
  return finish(*outer);
}

}  // namespace grasp::vision::detail
