#include "grasp/core/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace grasp {

MaybeError RasterParams::validate() const {
  if (!std::isfinite(resolution_mm) || resolution_mm < 0.01 || resolution_mm > 10.0) {
    return Error{ErrorCode::kInvalidArgument,
                 "resolution_mm must be within [0.01, 10] mm per pixel, got " +
                     std::to_string(resolution_mm)};
  }
  if (coverage == Coverage::kArea && supersample != 1 && supersample != 2 && supersample != 4 &&
      supersample != 8 && supersample != 16) {
    return Error{ErrorCode::kInvalidArgument,
                 "supersample must be 1, 2, 4, 8 or 16, got " + std::to_string(supersample)};
  }
  return std::nullopt;
}

namespace {

int first_at_or_above(double v, double step) {
  return grasp::first_at_or_above(v, step, 1.0 / step);
}
int last_at_or_below(double v, double step) {
  return grasp::last_at_or_below(v, step, 1.0 / step);
}

}  // namespace

PreparedQuad::PreparedQuad(const std::array<Vec2, 4>& quad) : p(quad) {
  ymin = ymax = quad[0].y;
  for (size_t e = 0; e < 4; ++e) {
    const Vec2 a = quad[e], b = quad[(e + 1) % 4];
    ymin = std::min(ymin, a.y);
    ymax = std::max(ymax, a.y);
    ylo[e] = std::min(a.y, b.y);
    yhi[e] = std::max(a.y, b.y);
    flat[e] = a.y == b.y;
    // (-dx)/(-dy) == dx/dy exactly: the half-turn symmetry of the spans survives.
    slope[e] = flat[e] ? 0.0 : (b.x - a.x) / (b.y - a.y);
  }
}

void quad_rows(const PreparedQuad& quad, double res, int& j0, int& j1) {
  j0 = first_at_or_above(quad.ymin, res);
  j1 = last_at_or_below(quad.ymax, res);
}

void quad_row_span(const PreparedQuad& quad, double res, int j, int& lo, int& hi) {
  const double y = lattice_center(j, res);
  double xmin = std::numeric_limits<double>::infinity();
  double xmax = -xmin;
  for (size_t e = 0; e < 4; ++e) {
    if (y < quad.ylo[e] || y > quad.yhi[e]) continue;
    const Vec2 a = quad.p[e];
    if (quad.flat[e]) {
      const Vec2 b = quad.p[(e + 1) % 4];
      xmin = std::min({xmin, a.x, b.x});
      xmax = std::max({xmax, a.x, b.x});
    } else {
      // Negating the quad and y negates x exactly (half-turn symmetry).
      const double x = a.x + (y - a.y) * quad.slope[e];
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
  }
  if (xmin > xmax) {
    lo = 1;
    hi = 0;
    return;
  }
  const double inv = 1.0 / res;
  lo = first_at_or_above(xmin, res, inv);
  hi = last_at_or_below(xmax, res, inv);
}

void quad_spans(const std::array<Vec2, 4>& quad_in, double res, QuadSpans& out) {
  const PreparedQuad quad(quad_in);
  int j0, j1;
  quad_rows(quad, res, j0, j1);
  out.j_begin = j0;
  const size_t rows = static_cast<size_t>(std::max(0, j1 - j0 + 1));
  out.lo.resize(rows);
  out.hi.resize(rows);
  for (size_t r = 0; r < rows; ++r)
    quad_row_span(quad, res, j0 + static_cast<int>(r), out.lo[r], out.hi[r]);
}

int64_t ObjectImage::box_sum(int i0, int i1, int j0, int j1) const {
  i0 = std::max(i0, window.i0) - window.i0;
  i1 = std::min(i1, window.i0 + window.width - 1) - window.i0;
  j0 = std::max(j0, window.j0) - window.j0;
  j1 = std::min(j1, window.j0 + window.height - 1) - window.j0;
  if (i0 > i1 || j0 > j1) return 0;
  const size_t stride = static_cast<size_t>(window.width + 1);
  auto at = [&](int i, int j) {
    return area_prefix[static_cast<size_t>(j) * stride + static_cast<size_t>(i)];
  };
  return at(i1 + 1, j1 + 1) - at(i0, j1 + 1) - at(i1 + 1, j0) + at(i0, j0);
}

bool ObjectImage::box_empty(double x0, double x1, double y0, double y1) const {
  const double inv = 1.0 / resolution_mm;
  // One pixel of slack each way: a conservative test (false only means "maybe"), so truncation
  // toward zero (at most one pixel off floor, always outward after the slack of 2) will do.
  auto lo = [inv](double v) {
    const double t = v * inv;
    return t > -1e9 && t < 1e9 ? static_cast<int>(t) - 2 : static_cast<int>(std::floor(t)) - 1;
  };
  auto hi = [inv](double v) {
    const double t = v * inv;
    return t > -1e9 && t < 1e9 ? static_cast<int>(t) + 2 : static_cast<int>(std::floor(t)) + 1;
  };
  return box_sum(lo(x0), hi(x1), lo(y0), hi(y1)) == 0;
}

int64_t ObjectImage::total() const {
  int64_t s = 0;
  for (uint16_t v : value) s += v;
  return s;
}

namespace {

// Global sub-sample index g of a lattice refined S times: centre (g + 0.5) / S * res.
double sub_center(int64_t g, int s, double res) {
  return (static_cast<double>(g) + 0.5) / s * res;
}

}  // namespace

namespace {

/// The sub-rows of window w, S per pixel row, in the global sub-sample lattice.
struct SubRows {
  double res;
  int S;
  int64_t count;   ///< sub-rows of the window
  int64_t g_row0;  ///< global index of its first sub-row

  /// Sub-rows [r0, r1) whose centre lies in [min(p.y, q.y), max(p.y, q.y)) (edge p-q, even-odd).
  void of_edge(const Vec2& p, const Vec2& q, int64_t& r0, int64_t& r1) const {
    const double lo = std::min(p.y, q.y), hi = std::max(p.y, q.y);
    r0 = static_cast<int64_t>(std::ceil(lo / res * S - 0.5)) - g_row0;
    while (r0 > 0 && sub_center(r0 - 1 + g_row0, S, res) >= lo) --r0;
    while (sub_center(r0 + g_row0, S, res) < lo) ++r0;
    r1 = static_cast<int64_t>(std::ceil(hi / res * S - 0.5)) - g_row0;
    while (sub_center(r1 + g_row0, S, res) < hi) ++r1;
    while (r1 > r0 && sub_center(r1 - 1 + g_row0, S, res) >= hi) --r1;
    r0 = std::clamp<int64_t>(r0, 0, count);
    r1 = std::clamp<int64_t>(r1, r0, count);
  }
};

/// Crossings of each sub-row with the polygon's edges, bucketed by sub-row (CSR): those of
/// sub-row r are xs[offset[r], offset[r + 1]), unsorted.
struct Crossings {
  std::vector<int64_t> offset;
  std::vector<double> xs;
};

Crossings row_crossings(const Polygon& poly, const SubRows& rows) {
  Crossings c;
  c.offset.assign(static_cast<size_t>(rows.count + 1), 0);
  const size_t n = poly.size();
  for (size_t k = 0; k < n; ++k) {
    const Vec2 p = poly[k], q = poly[(k + 1) % n];
    if (p.y == q.y) continue;
    int64_t r0, r1;
    rows.of_edge(p, q, r0, r1);
    for (int64_t r = r0; r < r1; ++r) ++c.offset[static_cast<size_t>(r + 1)];
  }
  for (size_t r = 1; r < c.offset.size(); ++r) c.offset[r] += c.offset[r - 1];
  c.xs.resize(static_cast<size_t>(c.offset.back()));
  std::vector<int64_t> fill(c.offset.begin(), c.offset.end() - 1);
  for (size_t k = 0; k < n; ++k) {
    const Vec2 p = poly[k], q = poly[(k + 1) % n];
    if (p.y == q.y) continue;
    int64_t r0, r1;
    rows.of_edge(p, q, r0, r1);
    for (int64_t r = r0; r < r1; ++r) {
      const double y = sub_center(r + rows.g_row0, rows.S, rows.res);
      c.xs[static_cast<size_t>(fill[static_cast<size_t>(r)]++)] =
          p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y);
    }
  }
  return c;
}

/// Adds to count (pixels of window w, row-major) the sub-samples of each sub-row between its
/// crossings taken in sorted pairs (even-odd fill): sub-columns with centre in [xa, xb], clipped
/// to the window.
void fill_between_crossings(Crossings& c, const SubRows& rows, const LatticeWindow& w,
                            std::vector<uint16_t>& count) {
  const double res = rows.res;
  const int S = rows.S;
  const int64_t g_col0 = static_cast<int64_t>(w.i0) * S;
  const int64_t sub_cols = static_cast<int64_t>(w.width) * S;
  // The pixels a span covers wholly gain S each: a difference array over the pixel row, summed
  // into it once its last sub-row is done, instead of a step per pixel per sub-row.
  std::vector<int32_t> whole(static_cast<size_t>(w.width) + 1, 0);
  for (int64_t r = 0; r < rows.count; ++r) {
    auto first = c.xs.begin() + c.offset[static_cast<size_t>(r)];
    auto last = c.xs.begin() + c.offset[static_cast<size_t>(r + 1)];
    std::sort(first, last);
    uint16_t* row = &count[static_cast<size_t>(r / S) * static_cast<size_t>(w.width)];
    // last - it, not it + 1 < last: with no crossing at all xs is empty and it + 1 would offset a
    // null pointer (UBSan, found by tests/fuzz/fuzz_raster).
    for (auto it = first; last - it >= 2; it += 2) {
      int64_t u0 = static_cast<int64_t>(std::ceil(*it / res * S - 0.5)) - g_col0;
      int64_t u1 = static_cast<int64_t>(std::floor(*(it + 1) / res * S - 0.5)) - g_col0;
      while (sub_center(u0 + g_col0, S, res) < *it) ++u0;
      while (sub_center(u0 - 1 + g_col0, S, res) >= *it) --u0;
      while (sub_center(u1 + g_col0, S, res) > *(it + 1)) --u1;
      while (sub_center(u1 + 1 + g_col0, S, res) <= *(it + 1)) ++u1;
      u0 = std::max<int64_t>(u0, 0);
      u1 = std::min<int64_t>(u1, sub_cols - 1);
      if (u0 > u1) continue;
      const int64_t p0 = u0 / S, p1 = u1 / S;
      if (p0 == p1) {
        row[p0] = static_cast<uint16_t>(row[p0] + (u1 - u0 + 1));
        continue;
      }
      row[p0] = static_cast<uint16_t>(row[p0] + (p0 * S + S - u0));
      row[p1] = static_cast<uint16_t>(row[p1] + (u1 - p1 * S + 1));
      if (p1 > p0 + 1) {
        whole[static_cast<size_t>(p0 + 1)] += S;
        whole[static_cast<size_t>(p1)] -= S;
      }
    }
    if ((r + 1) % S == 0 || r + 1 == rows.count) {
      int32_t run = 0;
      for (size_t i = 0; i < static_cast<size_t>(w.width); ++i) {
        run += whole[i];
        whole[i] = 0;
        row[i] = static_cast<uint16_t>(row[i] + run);
      }
      whole[static_cast<size_t>(w.width)] = 0;
    }
  }
}

/// Adds to count (pixels of window w, row-major) the sub-samples of each pixel that lie inside
/// poly (even-odd), S x S sub-samples per pixel. Edges beyond the window are clipped.
void accumulate(const Polygon& poly, double res, int S, const LatticeWindow& w,
                std::vector<uint16_t>& count) {
  const SubRows rows{res, S, static_cast<int64_t>(w.height) * S, static_cast<int64_t>(w.j0) * S};
  Crossings crossings = row_crossings(poly, rows);
  fill_between_crossings(crossings, rows, w, count);
}

/// Per-row and per-column running sums of img.value (ObjectImage::row_prefix, col_prefix).
void line_prefix_sums(ObjectImage& img) {
  const LatticeWindow& w = img.window;
  img.row_prefix.assign(static_cast<size_t>(w.height) * static_cast<size_t>(w.width + 1), 0);
  for (int j = 0; j < w.height; ++j) {
    int32_t* pre = &img.row_prefix[static_cast<size_t>(j) * static_cast<size_t>(w.width + 1)];
    const uint16_t* v = &img.value[static_cast<size_t>(j) * static_cast<size_t>(w.width)];
    for (int i = 0; i < w.width; ++i) pre[i + 1] = pre[i] + v[i];
  }
  const size_t cstride = static_cast<size_t>(w.height + 1);
  img.col_prefix.assign(static_cast<size_t>(w.width) * cstride, 0);
  for (int i = 0; i < w.width; ++i) {
    int32_t* pre = &img.col_prefix[static_cast<size_t>(i) * cstride];
    for (int j = 0; j < w.height; ++j) {
      pre[j + 1] =
          pre[j] +
          img.value[static_cast<size_t>(j) * static_cast<size_t>(w.width) + static_cast<size_t>(i)];
    }
  }
}

/// The summed-area table of img.value (ObjectImage::area_prefix), from its row sums.
void area_prefix_sums(ObjectImage& img) {
  const LatticeWindow& w = img.window;
  const size_t stride = static_cast<size_t>(w.width + 1);
  img.area_prefix.assign(static_cast<size_t>(w.height + 1) * stride, 0);
  for (int j = 0; j < w.height; ++j) {
    for (int i = 0; i < w.width; ++i) {
      const size_t at = static_cast<size_t>(j + 1) * stride + static_cast<size_t>(i + 1);
      img.area_prefix[at] =
          img.area_prefix[at - stride] +
          img.row_prefix[static_cast<size_t>(j) * stride + static_cast<size_t>(i + 1)];
    }
  }
}

/// O from the sub-sample counts (at most S x S a pixel: overlapping polygons of a union saturate)
/// and its prefix sums.
void finish(ObjectImage& img, const std::vector<uint16_t>& count, int S) {
  const int scale = kFull / (S * S);
  const int most = S * S;
  img.value.resize(count.size());
  for (size_t k = 0; k < count.size(); ++k)
    img.value[k] = static_cast<uint16_t>(std::min<int>(count[k], most) * scale);
  line_prefix_sums(img);
  area_prefix_sums(img);
}

Error too_many_pixels(double pixels, double res, int64_t max_pixels) {
  return Error{ErrorCode::kObjectTooLarge,
               "object image would need " + std::to_string(static_cast<int64_t>(pixels)) +
                   " pixels at " + std::to_string(res) + " mm/px; the limit is " +
                   std::to_string(max_pixels) + ": use a coarser resolution_mm"};
}

}  // namespace

Result<ObjectImage> rasterize(const Polygon& poly, const RasterParams& params, int64_t max_pixels) {
  if (auto p = params.validate()) return *p;
  if (poly.size() < 3) return Error{ErrorCode::kDegenerateObject, "polygon needs 3 vertices"};
  const double res = params.resolution_mm;
  const int S = params.coverage == Coverage::kArea ? params.supersample : 1;
  const Box b = bounding_box(poly);
  const double hx = std::max(std::abs(b.min.x), std::abs(b.max.x));
  const double hy = std::max(std::abs(b.min.y), std::abs(b.max.y));
  const double nx = std::ceil(hx / res) + 1, ny = std::ceil(hy / res) + 1;
  if (4.0 * nx * ny > static_cast<double>(max_pixels)) {
    return too_many_pixels(4 * nx * ny, res, max_pixels);
  }
  ObjectImage img;
  img.resolution_mm = res;
  img.coverage = params.coverage;
  img.window = {-static_cast<int>(nx), -static_cast<int>(ny), 2 * static_cast<int>(nx),
                2 * static_cast<int>(ny)};
  std::vector<uint16_t> count(
      static_cast<size_t>(img.window.width) * static_cast<size_t>(img.window.height), 0);
  accumulate(poly, res, S, img.window, count);
  finish(img, count, S);
  return img;
}

Result<ObjectImage> rasterize_union(const std::vector<Polygon>& polys, const RasterParams& params,
                                    const Box& clip, int64_t max_pixels) {
  if (auto p = params.validate()) return *p;
  const double res = params.resolution_mm;
  const int S = params.coverage == Coverage::kArea ? params.supersample : 1;
  Box b{{clip.max.x, clip.max.y}, {clip.min.x, clip.min.y}};
  for (const Polygon& poly : polys) {
    if (poly.size() < 3) return Error{ErrorCode::kDegenerateObject, "polygon needs 3 vertices"};
    const Box pb = bounding_box(poly);
    b.min = {std::min(b.min.x, pb.min.x), std::min(b.min.y, pb.min.y)};
    b.max = {std::max(b.max.x, pb.max.x), std::max(b.max.y, pb.max.y)};
  }
  b.min = {std::max(b.min.x, clip.min.x), std::max(b.min.y, clip.min.y)};
  b.max = {std::min(b.max.x, clip.max.x), std::min(b.max.y, clip.max.y)};
  ObjectImage img;
  img.resolution_mm = res;
  img.coverage = params.coverage;
  if (!(b.min.x <= b.max.x && b.min.y <= b.max.y)) {
    finish(img, {}, S);  // an empty window: holds nothing
    return img;
  }
  // Pixels whose centre lies in the box, and one more on every side.
  const int i0 = static_cast<int>(std::floor(b.min.x / res - 0.5)) - 1;
  const int i1 = static_cast<int>(std::ceil(b.max.x / res - 0.5)) + 1;
  const int j0 = static_cast<int>(std::floor(b.min.y / res - 0.5)) - 1;
  const int j1 = static_cast<int>(std::ceil(b.max.y / res - 0.5)) + 1;
  const double pixels = (static_cast<double>(i1) - i0 + 1) * (static_cast<double>(j1) - j0 + 1);
  if (pixels > static_cast<double>(max_pixels)) return too_many_pixels(pixels, res, max_pixels);
  img.window = {i0, j0, i1 - i0 + 1, j1 - j0 + 1};
  std::vector<uint16_t> count(
      static_cast<size_t>(img.window.width) * static_cast<size_t>(img.window.height), 0);
  for (const Polygon& poly : polys) accumulate(poly, res, S, img.window, count);
  finish(img, count, S);
  return img;
}

}  // namespace grasp
