#include "grasp/core/outline.h"

// The contacts of eqs (2)-(8) measured on the exact outline (docs/method.md, "Contacts").

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace grasp {

Outline::Outline(Polygon poly) : poly_(std::move(poly)) {
  sign_ = signed_area(poly_) >= 0 ? 1.0 : -1.0;
  const Box b = bounding_box(poly_);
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
  columns_ = static_cast<int>(w / cell_) + 1;
  rows_ = static_cast<int>(hgt / cell_) + 1;
  std::vector<int> count(static_cast<size_t>(columns_) * static_cast<size_t>(rows_) + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t k = 0; k < n; ++k) {
      const std::array<Vec2, 2> e = {poly_[k], poly_[(k + 1) % n]};
      const double slack = 1e-9 * cell_ + 1e-12;  // a point on a cell's border is in both
      const int lo = row_of(std::min(e[0].y, e[1].y) - slack);
      const int hi = row_of(std::max(e[0].y, e[1].y) + slack);
      for (int j = lo; j <= hi; ++j) {
        const auto [c0, c1] =
            cell_columns(e.data(), 2, grid_min_.y + j * cell_, grid_min_.y + (j + 1) * cell_);
        for (int c = c0; c <= c1; ++c) {
          const auto cell =
              static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(c);
          if (pass == 0) {
            ++count[cell + 1];
          } else {
            cell_edges_[static_cast<size_t>(count[cell]++)] = static_cast<int>(k);
          }
        }
      }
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
  const double row = std::floor((y - grid_min_.y) / cell_);
  return static_cast<int>(std::clamp(row, 0.0, static_cast<double>(rows_ - 1)));
}

std::array<int, 2> Outline::cell_columns(const Vec2* q, std::size_t n, double y0, double y1) const {
  const double slack = 1e-9 * cell_ + 1e-12;  // a point on a cell's border is in both cells
  y0 -= slack;
  y1 += slack;
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (size_t k = 0; k < n; ++k) {
    const Vec2 a = q[k], b = q[(k + 1) % n];
    if (std::max(a.y, b.y) < y0 || std::min(a.y, b.y) > y1) continue;
    double t0 = 0, t1 = 1;
    const double dy = b.y - a.y;
    if (dy != 0) {
      double u0 = (y0 - a.y) / dy, u1 = (y1 - a.y) / dy;
      if (u0 > u1) std::swap(u0, u1);
      t0 = std::max(t0, u0);
      t1 = std::min(t1, u1);
      if (t0 > t1) continue;
    }
    const double xa = a.x + t0 * (b.x - a.x), xb = a.x + t1 * (b.x - a.x);
    x_lo = std::min({x_lo, xa, xb});
    x_hi = std::max({x_hi, xa, xb});
  }
  if (!(x_lo <= x_hi)) return {1, 0};
  const int last = columns_ - 1;
  const double from = std::floor((x_lo - slack - grid_min_.x) / cell_);
  const double to = std::floor((x_hi + slack - grid_min_.x) / cell_);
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
  double y_lo = q[0].y, y_hi = q[0].y;
  for (const Vec2& p : q) {
    y_lo = std::min(y_lo, p.y);
    y_hi = std::max(y_hi, p.y);
  }
  const double slack = 1e-9 * cell_ + 1e-12;
  if (y_hi < grid_min_.y - slack || y_lo > grid_min_.y + rows_ * cell_ + slack) return;
  const int lo = row_of(y_lo - slack), hi = row_of(y_hi + slack);
  for (int j = lo; j <= hi; ++j) {
    const auto [c0, c1] =
        cell_columns(q.data(), q.size(), grid_min_.y + j * cell_, grid_min_.y + (j + 1) * cell_);
    for (int c = c0; c <= c1; ++c) {
      const auto cell =
          static_cast<size_t>(j) * static_cast<size_t>(columns_) + static_cast<size_t>(c);
      for (int i = cell_begin_[cell]; i < cell_begin_[cell + 1]; ++i) {
        const auto e = static_cast<size_t>(cell_edges_[static_cast<size_t>(i)]);
        if (marks.mark[e] == marks.generation) continue;
        marks.mark[e] = marks.generation;
        f(e);
      }
    }
  }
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

Box strip_box(Vec2 base, Vec2 dir, Vec2 normal, double length, double t0, double t1) {
  Box b{{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()},
        {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}};
  for (double s : {0.0, length}) {
    for (double t : {t0, t1}) {
      const Vec2 p = base + s * dir + t * normal;
      b.min = {std::min(b.min.x, p.x), std::min(b.min.y, p.y)};
      b.max = {std::max(b.max.x, p.x), std::max(b.max.y, p.y)};
    }
  }
  return b;
}

}  // namespace

void Outline::strip_edge(size_t k, Vec2 base, Vec2 dir, Vec2 normal, double length, double t0,
                         double t1, const Box& box, std::vector<StripSegment>& out) const {
  const size_t n = poly_.size();
  const Vec2 pa = poly_[k], pb = poly_[(k + 1) % n];
  if (std::max(pa.x, pb.x) < box.min.x || std::min(pa.x, pb.x) > box.max.x) return;
  if (std::max(pa.y, pb.y) < box.min.y || std::min(pa.y, pb.y) > box.max.y) return;
  Vec2 a{dot(pa - base, dir), dot(pa - base, normal)};
  Vec2 b{dot(pb - base, dir), dot(pb - base, normal)};
  if (!clip_to_box(a, b, 0.0, length, t0, t1)) return;
  const Vec2 edge = pb - pa;
  const double len = norm(edge);
  if (len == 0) return;
  out.push_back({{a.x, t1 - a.y}, {b.x, t1 - b.y}, (sign_ / len) * rot90(edge)});
}

void Outline::axis_edge(size_t k, Vec2 start, Vec2 dir, Vec2 normal, double length,
                        std::vector<double>& cuts) const {
  const size_t n = poly_.size();
  const Vec2 pa = poly_[k], pb = poly_[(k + 1) % n];
  const double ta = dot(pa - start, normal), tb = dot(pb - start, normal);
  if ((ta > 0) == (tb > 0)) return;
  const double f = ta / (ta - tb);
  const double s = dot(pa + f * (pb - pa) - start, dir);
  if (s > 0 && s < length) cuts.push_back(s);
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
  const Box box = strip_box(base, dir, normal, length, t0, t1);
  const std::array<Vec2, 4> quad = {base + t0 * normal, base + length * dir + t0 * normal,
                                    base + length * dir + t1 * normal, base + t1 * normal};
  for_edges_near(quad,
                 [&](size_t k) { strip_edge(k, base, dir, normal, length, t0, t1, box, out); });
  return out;
}

std::vector<std::array<double, 2>> Outline::inside_intervals(Vec2 base, Vec2 dir, Vec2 normal,
                                                             double length, double t) const {
  const Vec2 start = base + t * normal, end = start + length * dir;
  std::vector<double> cuts;
  for_edges_near({start, end, end, start},
                 [&](size_t k) { axis_edge(k, start, dir, normal, length, cuts); });
  std::vector<std::array<double, 2>> out;
  axis_intervals(start, length, cuts, out);
  return out;
}

void Outline::strip_and_axis(Vec2 base, Vec2 dir, Vec2 normal, double length, double h,
                             StripScratch& scratch) const {
  scratch.segments.clear();
  scratch.axis.clear();
  scratch.cuts.clear();
  const Box box = strip_box(base, dir, normal, length, 0.0, h);
  const std::array<Vec2, 4> quad = {base, base + length * dir, base + length * dir + h * normal,
                                    base + h * normal};
  // The axis (t = 0) is a side of the strip: every edge that crosses it is near the strip.
  for_edges_near(quad, [&](size_t k) {
    axis_edge(k, base, dir, normal, length, scratch.cuts);
    strip_edge(k, base, dir, normal, length, 0.0, h, box, scratch.segments);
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

  void add(double s0, double s1, double p0, double p1, double delta) {
    if (s1 <= s0) return;
    depth = std::max({depth, p0, p1});
    // Split where p crosses δ and 2δ; w is linear on each piece.
    double cuts[4] = {s0, s1, s1, s1};
    int m = 1;
    for (double level : {delta, 2 * delta}) {
      if ((p0 - level) * (p1 - level) < 0) cuts[m++] = s0 + (level - p0) / (p1 - p0) * (s1 - s0);
    }
    cuts[m] = s1;
    std::sort(cuts, cuts + m + 1);
    auto p_at = [&](double s) { return p0 + (p1 - p0) * (s - s0) / (s1 - s0); };
    auto w_at = [&](double p) { return std::clamp(p / delta - 1.0, 0.0, 1.0); };
    for (int k = 0; k < m; ++k) {
      const double a = cuts[k], b = cuts[k + 1];
      add_linear_w(a, b, w_at(p_at(a)), w_at(p_at(b)));
    }
  }
};

double u_at(const StripSegment& g, double s) {
  return g.a.y + (g.b.y - g.a.y) * (s - g.a.x) / (g.b.x - g.a.x);
}

std::optional<Contact> link_contact(const Outline& object, const LinkFrame& f, double h,
                                    double delta) {
  const double len = f.length_mm;
  thread_local Outline::StripScratch scratch;
  thread_local std::vector<double> breaks;
  thread_local std::vector<const StripSegment*> active;
  thread_local std::vector<std::pair<double, const StripSegment*>> order;
  // The outline inside A_n and, where the object crosses the link's axis, where it fills A_n to
  // the full depth h.
  object.strip_and_axis(f.base, f.dir, f.normal, len, h, scratch);
  std::vector<StripSegment>& segs = scratch.segments;
  const std::vector<std::array<double, 2>>& axis = scratch.axis;
  if (segs.empty() && axis.empty()) return std::nullopt;
  breaks.assign({0.0, len});
  for (const StripSegment& g : segs) {
    breaks.push_back(g.a.x);
    breaks.push_back(g.b.x);
  }
  for (const auto& iv : axis) {
    breaks.push_back(iv[0]);
    breaks.push_back(iv[1]);
  }
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  // Segments that span an interval's interior, by the sweep over s.
  std::erase_if(segs, [](const StripSegment& g) { return g.a.x == g.b.x; });
  for (StripSegment& g : segs) {
    if (g.a.x > g.b.x) std::swap(g.a, g.b);
  }
  std::sort(segs.begin(), segs.end(),
            [](const StripSegment& x, const StripSegment& y) { return x.a.x < y.a.x; });
  Profile pr;
  active.clear();
  size_t next = 0, iv = 0;
  for (size_t k = 0; k + 1 < breaks.size(); ++k) {
    const double s0 = breaks[k], s1 = breaks[k + 1], mid = 0.5 * (s0 + s1);
    if (s1 <= s0) continue;
    while (next < segs.size() && segs[next].a.x <= s0) active.push_back(&segs[next++]);
    std::erase_if(active, [&](const StripSegment* g) { return g->b.x <= s0; });
    while (iv < axis.size() && axis[iv][1] <= s0) ++iv;
    const bool on_axis = iv < axis.size() && axis[iv][0] <= s0 && axis[iv][1] >= s1;
    order.clear();
    for (const StripSegment* g : active) order.push_back({u_at(*g, mid), g});
    std::sort(order.begin(), order.end(),
              [](const auto& x, const auto& y) { return x.first > y.first; });
    // Cross-section at mid, from the axis (u = h) down to the face (u = 0): inside toggles at
    // each segment. Linear in s on the interval, so its value at mid integrates exactly.
    bool inside = on_axis;
    double above = h, measure = 0;
    for (const auto& [u, g] : order) {
      if (inside) measure += above - u;
      inside = !inside;
      above = u;
    }
    if (inside) measure += above;
    pr.area += measure * (s1 - s0);
    if (on_axis) {
      pr.add(s0, s1, h, h, delta);
    } else if (!order.empty()) {
      const StripSegment& top = *order.front().second;
      pr.add(s0, s1, u_at(top, s0), u_at(top, s1), delta);
    }
  }
  if (pr.max_w <= 0 || pr.w <= 0) return std::nullopt;
  Contact c;
  const double s_c = pr.sw / pr.w;
  c.center = f.base + s_c * f.dir + h * f.normal;
  c.l_mid_mm = std::abs(s_c - 0.5 * len);
  c.length_mm = std::min(len, pr.w);
  c.area_mm2 = pr.area;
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
  for (int n = 0; n < kLinkCount; ++n) {
    out[static_cast<size_t>(n)] =
        link_contact(object, links[static_cast<size_t>(n)], strip_mm, contact_depth_mm);
  }
  return out;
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
