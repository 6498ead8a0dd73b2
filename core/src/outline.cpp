#include "grasp/core/outline.h"

// The contacts of eqs (2)-(8) measured on the exact outline (docs/method.md, "Contacts").

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace grasp {

namespace {

/// A side of a convex polygon (or a segment), ready for the x range it spans within horizontal
/// bands: x = x0 + (y - y_lo) slope for y in [y_lo, y_hi]; a horizontal side spans [x0, x1].
struct Side {
  double y_lo, y_hi, x0, x1, slope;
  bool flat;
};

template <std::size_t N>
std::array<Side, N> sides_of(const std::array<Vec2, N>& q) {
  std::array<Side, N> out{};
  for (std::size_t k = 0; k < N; ++k) {
    Vec2 a = q[k], b = q[(k + 1) % N];
    if (a.y > b.y) std::swap(a, b);
    Side& e = out[k];
    e.y_lo = a.y;
    e.y_hi = b.y;
    e.flat = b.y == a.y;
    e.x0 = e.flat ? std::min(a.x, b.x) : a.x;
    e.x1 = e.flat ? std::max(a.x, b.x) : b.x;
    e.slope = e.flat ? 0.0 : (b.x - a.x) / (b.y - a.y);
  }
  return out;
}

/// The x range of the sides within [y0, y1]; x_lo > x_hi when none reaches it.
template <std::size_t N>
std::array<double, 2> x_range(const std::array<Side, N>& sides, double y0, double y1) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (const Side& e : sides) {
    if (e.y_hi < y0 || e.y_lo > y1) continue;
    if (e.flat) {
      x_lo = std::min(x_lo, e.x0);
      x_hi = std::max(x_hi, e.x1);
      continue;
    }
    const double xa = e.x0 + (std::max(y0, e.y_lo) - e.y_lo) * e.slope;
    const double xb = e.x0 + (std::min(y1, e.y_hi) - e.y_lo) * e.slope;
    x_lo = std::min({x_lo, xa, xb});
    x_hi = std::max({x_hi, xa, xb});
  }
  return {x_lo, x_hi};
}

}  // namespace

template <std::size_t N, typename F>
void Outline::for_cells(const std::array<Vec2, N>& q, F&& f) const {
  double y_lo = q[0].y, y_hi = q[0].y;
  for (const Vec2& p : q) {
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
  }
  const double slack = 1e-9 * cell_ + 1e-12;  // a point on a cell's border is in both cells
  if (y_hi < grid_min_.y - slack || y_lo > grid_min_.y + rows_ * cell_ + slack) return;
  const int lo = row_of(y_lo - slack), hi = row_of(y_hi + slack);
  const auto sides = sides_of(q);
  for (int j = lo; j <= hi; ++j) {
    const auto [x_lo, x_hi] =
        x_range(sides, grid_min_.y + j * cell_ - slack, grid_min_.y + (j + 1) * cell_ + slack);
    const auto [c0, c1] = columns_between(x_lo, x_hi);
    for (int c = c0; c <= c1; ++c) {
      f(static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(c));
    }
  }
}

Outline::Outline(Polygon poly) : poly_(std::move(poly)) {
  sign_ = signed_area(poly_) >= 0 ? 1.0 : -1.0;
  inward_.resize(poly_.size());
  for (size_t k = 0; k < poly_.size(); ++k) {
    const Vec2 edge = poly_[(k + 1) % poly_.size()] - poly_[k];
    const double len = norm(edge);
    inward_[k] = len == 0 ? Vec2{0, 0} : (sign_ / len) * rot90(edge);
  }
  const Box b = bounding_box(poly_);
  box_ = b;
  const auto bands =
      static_cast<int>(std::clamp(std::sqrt(static_cast<double>(poly_.size())), 1.0, 4096.0));
  y_min_ = b.min.y;
  band_h_ = std::max((b.max.y - b.min.y) / bands, 1e-9);
  bands_.assign(static_cast<size_t>(bands), {});
  const size_t n = poly_.size();
  for (size_t k = 0; k < n; ++k) {
    const Vec2 a = poly_[k], c = poly_[(k + 1) % n];
    const int lo =
        std::clamp(static_cast<int>((std::min(a.y, c.y) - y_min_) / band_h_), 0, bands - 1);
    const int hi =
        std::clamp(static_cast<int>((std::max(a.y, c.y) - y_min_) / band_h_), 0, bands - 1);
    for (int j = lo; j <= hi; ++j) bands_[static_cast<size_t>(j)].push_back(static_cast<int>(k));
  }
  // The grid: about two cells per edge (traced outlines' edges are short, so most lie in one or
  // two cells), at most 512 a side. A cell lists every edge that may cross it.
  const double w = b.max.x - b.min.x, hgt = b.max.y - b.min.y;
  grid_min_ = b.min;
  cell_ = std::max({std::sqrt(w * hgt / std::max(2.0 * static_cast<double>(n), 1.0)),
                    std::max(w, hgt) / 512.0, 1e-6});
  per_cell_ = 1.0 / cell_;
  columns_ = static_cast<int>(w / cell_) + 1;
  rows_ = static_cast<int>(hgt / cell_) + 1;
  std::vector<int> count(static_cast<size_t>(columns_) * static_cast<size_t>(rows_) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t k = 0; k < n; ++k) {
      for_cells(std::array<Vec2, 2>{poly_[k], poly_[(k + 1) % n]}, [&](size_t cell) {
        if (pass == 0) {
          ++count[cell + 1];
        } else {
          cell_edges_[static_cast<size_t>(count[cell]++)] = static_cast<int>(k);
        }
      });
    }
    if (pass == 0) {
      for (size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
      cell_begin_ = count;
      cell_edges_.assign(static_cast<size_t>(count.back()), 0);
    }
  }
}

int Outline::row_of(double y) const {
  // Clamped before the cast: a point far beyond a small part is many cells away.
  const double row = std::floor((y - grid_min_.y) * per_cell_);
  return static_cast<int>(std::clamp(row, 0.0, static_cast<double>(rows_ - 1)));
}

std::array<int, 2> Outline::columns_between(double x_lo, double x_hi) const {
  const double slack = 1e-9 * cell_ + 1e-12;  // a point on a cell's border is in both cells
  if (!(x_lo <= x_hi)) return {1, 0};
  const int last = columns_ - 1;
  const double from = std::floor((x_lo - slack - grid_min_.x) * per_cell_);
  const double to = std::floor((x_hi + slack - grid_min_.x) * per_cell_);
  if (to < 0 || from > last) return {1, 0};
  return {static_cast<int>(std::max(from, 0.0)), static_cast<int>(std::min(to, double(last)))};
}

namespace {

/// Which edges a thread's query has reported: edge e when mark[e] == generation.
struct EdgeMarks {
  std::vector<std::uint32_t> mark;
  std::uint32_t generation = 0;
};

}  // namespace

template <typename F>
void Outline::for_edges_near(const std::array<Vec2, 4>& q, F&& f) const {
  thread_local EdgeMarks marks;
  const size_t n = poly_.size();
  if (marks.mark.size() < n) marks.mark.resize(n, 0);
  if (++marks.generation == 0) {
    std::fill(marks.mark.begin(), marks.mark.end(), 0);
    marks.generation = 1;
  }
  for_cells(q, [&](size_t cell) {
    for (int i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
      const auto e = static_cast<size_t>(cell_edges_[static_cast<size_t>(i)]);
      if (marks.mark[e] == marks.generation) continue;
      marks.mark[e] = marks.generation;
      f(e);
    }
  });
}

/// Calls f(edge id) once for every edge whose y range may meet [y0, y1].
template <typename F>
void Outline::for_edges_in_rows(double y0, double y1, F&& f) const {
  const int last = static_cast<int>(bands_.size()) - 1;
  const int lo = std::clamp(static_cast<int>(std::floor((y0 - y_min_) / band_h_)), 0, last);
  const int hi = std::clamp(static_cast<int>(std::floor((y1 - y_min_) / band_h_)), 0, last);
  const size_t n = poly_.size();
  for (int j = lo; j <= hi; ++j) {
    for (int e : bands_[static_cast<size_t>(j)]) {
      // An edge listed in several bands is visited in the first of them the query reaches.
      const double ey =
          std::min(poly_[static_cast<size_t>(e)].y, poly_[(static_cast<size_t>(e) + 1) % n].y);
      const int first = std::clamp(static_cast<int>((ey - y_min_) / band_h_), 0, last);
      if (j == std::max(first, lo)) f(static_cast<size_t>(e));
    }
  }
}

bool Outline::contains(Vec2 p) const {
  if (p.x < box_.min.x || p.x > box_.max.x || p.y < box_.min.y || p.y > box_.max.y) return false;
  bool inside = false;
  const size_t n = poly_.size();
  for_edges_in_rows(p.y, p.y, [&](size_t k) {
    const Vec2 a = poly_[k], b = poly_[(k + 1) % n];
    if ((a.y > p.y) == (b.y > p.y)) return;
    const double x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
    if (x > p.x) inside = !inside;
  });
  return inside;
}

namespace {

/// Clips the segment a-b to [s0, s1] x [t0, t1] (Liang-Barsky); false when nothing is inside.
bool clip_to_box(Vec2& a, Vec2& b, double s0, double s1, double t0, double t1) {
  if ((a.x < s0 && b.x < s0) || (a.x > s1 && b.x > s1) || (a.y < t0 && b.y < t0) ||
      (a.y > t1 && b.y > t1)) {
    return false;  // wholly beyond one side
  }
  if (a.x >= s0 && a.x <= s1 && b.x >= s0 && b.x <= s1 && a.y >= t0 && a.y <= t1 && b.y >= t0 &&
      b.y <= t1) {
    return true;  // wholly inside
  }
  double lo = 0, hi = 1;
  const Vec2 d = b - a;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - s0, s1 - a.x, a.y - t0, t1 - a.y};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;
      continue;
    }
    const double r = q[k] / p[k];
    if (p[k] < 0) {
      lo = std::max(lo, r);
    } else {
      hi = std::min(hi, r);
    }
    if (lo > hi) return false;
  }
  const Vec2 a0 = a;
  a = a0 + lo * d;
  b = a0 + hi * d;
  return true;
}

}  // namespace

void Outline::strip_piece(size_t k, Vec2 a, Vec2 b, double length, double t0, double t1,
                          std::vector<StripSegment>& out) const {
  if (!clip_to_box(a, b, 0.0, length, t0, t1)) return;
  const Vec2 inward = inward_[k];
  if (inward.x == 0 && inward.y == 0) return;  // a zero-length edge
  out.push_back({{a.x, t1 - a.y}, {b.x, t1 - b.y}, inward});
}

void Outline::axis_cut(size_t k, double ta, double tb, Vec2 start, Vec2 dir, double length,
                       std::vector<double>& cuts) const {
  if ((ta > 0) == (tb > 0)) return;
  const Vec2 pa = poly_[k], pb = poly_[(k + 1) % poly_.size()];
  const double f = ta / (ta - tb);
  const double s = dot(pa + f * (pb - pa) - start, dir);
  if (s > 0 && s < length) cuts.push_back(s);
}

std::array<Vec2, 2> Outline::edge_in_frame(size_t k, Vec2 origin, Vec2 dir, Vec2 normal) const {
  const Vec2 da = poly_[k] - origin, db = poly_[(k + 1) % poly_.size()] - origin;
  return {Vec2{dot(da, dir), dot(da, normal)}, Vec2{dot(db, dir), dot(db, normal)}};
}

void Outline::axis_intervals(Vec2 start, double length, std::vector<double>& cuts,
                             std::vector<std::array<double, 2>>& out) const {
  std::sort(cuts.begin(), cuts.end());
  bool inside = contains(start);
  double from = 0;
  for (double s : cuts) {
    if (inside) out.push_back({from, s});
    inside = !inside;
    from = s;
  }
  if (inside) out.push_back({from, length});
}

std::vector<StripSegment> Outline::clip_to_strip(Vec2 base, Vec2 dir, Vec2 normal, double length,
                                                 double t0, double t1) const {
  std::vector<StripSegment> out;
  const std::array<Vec2, 4> quad = {base + t0 * normal, base + length * dir + t0 * normal,
                                    base + length * dir + t1 * normal, base + t1 * normal};
  for_edges_near(quad, [&](size_t k) {
    const auto [a, b] = edge_in_frame(k, base, dir, normal);
    strip_piece(k, a, b, length, t0, t1, out);
  });
  return out;
}

std::vector<std::array<double, 2>> Outline::inside_intervals(Vec2 base, Vec2 dir, Vec2 normal,
                                                             double length, double t) const {
  const Vec2 start = base + t * normal, end = start + length * dir;
  std::vector<double> cuts;
  for_edges_near({start, end, end, start}, [&](size_t k) {
    const auto [a, b] = edge_in_frame(k, start, dir, normal);
    axis_cut(k, a.y, b.y, start, dir, length, cuts);
  });
  std::vector<std::array<double, 2>> out;
  axis_intervals(start, length, cuts, out);
  return out;
}

void Outline::strip_and_axis(Vec2 base, Vec2 dir, Vec2 normal, double length, double h,
                             StripScratch& scratch) const {
  scratch.segments.clear();
  scratch.axis.clear();
  scratch.cuts.clear();
  const std::array<Vec2, 4> quad = {base, base + length * dir, base + length * dir + h * normal,
                                    base + h * normal};
  // The axis (t = 0) is a side of the strip: every edge that crosses it is near the strip.
  for_edges_near(quad, [&](size_t k) {
    const auto [a, b] = edge_in_frame(k, base, dir, normal);
    axis_cut(k, a.y, b.y, base, dir, length, scratch.cuts);
    strip_piece(k, a, b, length, 0.0, h, scratch.segments);
  });
  axis_intervals(base, length, scratch.cuts, scratch.axis);
}

namespace {

/// Integrals of the weight w = clamp(p / δ - 1, 0, 1) over [s0, s1] where p runs linearly from
/// p0 to p1: ∫ w ds, ∫ s w ds, max w and the span where w > 0.
struct Profile {
  double w = 0, sw = 0, max_w = 0, area = 0, depth = 0;
  double first = std::numeric_limits<double>::infinity();
  double last = -std::numeric_limits<double>::infinity();

  void add_linear_w(double s0, double s1, double w0, double w1) {
    if (s1 <= s0 || (w0 <= 0 && w1 <= 0)) return;
    const double d = s1 - s0;
    w += 0.5 * (w0 + w1) * d;
    // ∫ s w over a trapezoid: d/6 (s0 (2 w0 + w1) + s1 (w0 + 2 w1)).
    sw += d / 6.0 * (s0 * (2 * w0 + w1) + s1 * (w0 + 2 * w1));
    max_w = std::max({max_w, w0, w1});
    first = std::min(first, s0);
    last = std::max(last, s1);
  }

  /// p runs linearly from p0 at s0 to p1 at s1; w = clamp(p / δ - 1, 0, 1) is linear between
  /// where p crosses δ (w = 0) and 2δ (w = 1).
  void add(double s0, double s1, double p0, double p1, double delta) {
    if (s1 <= s0) return;
    const double full = 2 * delta;
    if (p0 <= delta && p1 <= delta) return;  // w = 0 throughout
    if (p0 >= full && p1 >= full) return add_linear_w(s0, s1, 1, 1);
    const double w0 = std::clamp(p0 / delta - 1.0, 0.0, 1.0);
    const double w1 = std::clamp(p1 / delta - 1.0, 0.0, 1.0);
    // The crossings of δ and 2δ inside (s0, s1), in the order s meets them.
    double at[2], w_of[2];
    int m = 0;
    const double per_p = (s1 - s0) / (p1 - p0);  // p0 != p1: one of them is strictly inside
    for (const double level : {delta, full}) {
      if ((p0 - level) * (p1 - level) < 0) {
        at[m] = s0 + (level - p0) * per_p;
        w_of[m++] = level == delta ? 0.0 : 1.0;
      }
    }
    if (m == 2 && at[1] < at[0]) {
      std::swap(at[0], at[1]);
      std::swap(w_of[0], w_of[1]);
    }
    double from = s0, w_from = w0;
    for (int k = 0; k < m; ++k) {
      add_linear_w(from, at[k], w_from, w_of[k]);
      from = at[k];
      w_from = w_of[k];
    }
    add_linear_w(from, s1, w_from, w1);
  }
};

std::optional<Contact> link_contact(const Outline& object, const LinkFrame& f, double h,
                                    double delta) {
  const double len = f.length_mm;
  thread_local Outline::StripScratch scratch;
  thread_local std::vector<double> breaks;
  thread_local std::vector<std::size_t> active;  // segments spanning the sweep's interval
  thread_local std::vector<double> slope;        // du/ds of each segment
  // The outline inside A_n and, where the object crosses the link's axis, where it fills A_n to
  // the full depth h.
  object.strip_and_axis(f.base, f.dir, f.normal, len, h, scratch);
  std::vector<StripSegment>& segs = scratch.segments;
  const std::vector<std::array<double, 2>>& axis = scratch.axis;
  if (segs.empty() && axis.empty()) return std::nullopt;
  Profile pr;
  // The area of the object inside A_n by Green's theorem over its boundary there: each piece of
  // outline adds ∫ u ds (s increasing) when the object lies below it (toward the face u = 0) and
  // takes it away when above; the axis adds h where the object fills it; the face (u = 0) and
  // the ends (ds = 0) add nothing.
  for (const auto& iv : axis) pr.area += h * (iv[1] - iv[0]);
  for (StripSegment& g : segs) {
    if (g.a.x > g.b.x) std::swap(g.a, g.b);
    const double below = dot(g.inward, f.normal) > 0 ? 1.0 : -1.0;
    pr.area += below * 0.5 * (g.a.y + g.b.y) * (g.b.x - g.a.x);
  }
  // The deepest point: where the object fills A_n to the axis, else the deepest end of a piece
  // across s (the profile's top at each s is the deepest piece there). The sweep then needs only
  // the pieces deeper than δ somewhere: one nowhere deeper gives w = 0 where it is on top, and
  // so does every piece below it.
  for (const auto& iv : axis) {
    if (iv[1] > iv[0]) pr.depth = h;
  }
  for (const StripSegment& g : segs) {
    if (g.a.x != g.b.x) pr.depth = std::max({pr.depth, g.a.y, g.b.y});
  }
  std::erase_if(segs, [&](const StripSegment& g) { return std::max(g.a.y, g.b.y) <= delta; });
  // The sweep's breaks: the ends of every piece (across s or not) and of the axis' intervals.
  // The pieces' starts come sorted with the pieces; the rest are sorted apart and merged in.
  thread_local std::vector<double> rest;
  rest.assign({0.0, len});
  for (const StripSegment& g : segs) rest.push_back(g.b.x);
  for (const auto& iv : axis) {
    rest.push_back(iv[0]);
    rest.push_back(iv[1]);
  }
  std::sort(rest.begin(), rest.end());
  // Segments that span an interval's interior, by the sweep over s.
  std::sort(segs.begin(), segs.end(),
            [](const StripSegment& x, const StripSegment& y) { return x.a.x < y.a.x; });
  breaks.clear();
  for (size_t i = 0, j = 0; i < rest.size() || j < segs.size();) {
    const bool from_rest = j == segs.size() || (i < rest.size() && rest[i] < segs[j].a.x);
    const double v = from_rest ? rest[i++] : segs[j++].a.x;
    if (breaks.empty() || v != breaks.back()) breaks.push_back(v);
  }
  std::erase_if(segs, [](const StripSegment& g) { return g.a.x == g.b.x; });
  slope.resize(segs.size());
  for (size_t k = 0; k < segs.size(); ++k) {
    slope[k] = (segs[k].b.y - segs[k].a.y) / (segs[k].b.x - segs[k].a.x);
  }
  const auto u_at = [&](size_t k, double at) {
    return segs[k].a.y + slope[k] * (at - segs[k].a.x);
  };
  active.clear();
  size_t next = 0, iv = 0;
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double s0 = breaks[k], s1 = breaks[k + 1], mid = 0.5 * (s0 + s1);
    if (s1 <= s0) continue;
    while (next < segs.size() && segs[next].a.x <= s0) active.push_back(next++);
    std::erase_if(active, [&](size_t g) { return segs[g].b.x <= s0; });
    while (iv < axis.size() && axis[iv][1] <= s0) ++iv;
    const bool on_axis = iv < axis.size() && axis[iv][0] <= s0 && axis[iv][1] >= s1;
    if (on_axis) {
      pr.add(s0, s1, h, h, delta);
      continue;
    }
    // The deepest object point at s: the outline nearest the axis (no segment crosses another
    // inside the interval, so the one highest at mid is highest throughout).
    size_t top = segs.size();
    double top_u = -std::numeric_limits<double>::infinity();
    for (const size_t g : active) {
      const double u = u_at(g, mid);
      if (u > top_u) {
        top_u = u;
        top = g;
      }
    }
    if (top < segs.size()) pr.add(s0, s1, u_at(top, s0), u_at(top, s1), delta);
  }
  if (pr.max_w <= 0 || pr.w <= 0) return std::nullopt;
  Contact c;
  const double s_c = pr.sw / pr.w;
  c.center = f.base + s_c * f.dir + h * f.normal;
  c.l_mid_mm = std::abs(s_c - 0.5 * len);
  c.length_mm = std::min(len, pr.w);
  c.area_mm2 = std::clamp(pr.area, 0.0, h * len);
  c.depth_mm = std::min(h, pr.depth);
  c.weight = std::min(1.0, pr.max_w);
  c.s_begin_mm = pr.first;
  c.s_end_mm = pr.last;
  return c;
}

}  // namespace

Contacts measure_contacts(const Outline& object, const std::array<LinkFrame, kLinkCount>& links,
                          double strip_mm, double contact_depth_mm) {
  Contacts out;
  measure_contacts_within(object, links, strip_mm, contact_depth_mm,
                          std::numeric_limits<double>::infinity(), 0, out);
  return out;
}

bool measure_contacts_within(const Outline& object, const std::array<LinkFrame, kLinkCount>& links,
                             double strip_mm, double contact_depth_mm, double max_depth_mm,
                             int first, Contacts& out) {
  out = {};
  for (int k = 0; k < kLinkCount; ++k) {
    const auto n = static_cast<size_t>((first + k) % kLinkCount);
    out[n] = link_contact(object, links[n], strip_mm, contact_depth_mm);
    if (out[n] && out[n]->depth_mm > max_depth_mm) return false;
  }
  return true;
}

bool touches_palm(const Contacts& c) {
  return c[kPalm].has_value();
}
bool touches_index(const Contacts& c) {
  return c[0] || c[1] || c[2];
}
bool touches_thumb(const Contacts& c) {
  return c[4] || c[5];
}
bool enveloping(const Contacts& c) {
  return touches_palm(c) && touches_index(c) && touches_thumb(c);
}

}  // namespace grasp
