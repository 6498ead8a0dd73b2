#pragma once
/// The object image O(r, c) of section 3.1 and the pixel lattice shared by every image.
///
/// Pixel centres sit on the lattice ((i + 0.5) res, (j + 0.5) res) of the object frame (centroid
/// at the origin): a lattice symmetric under half and quarter turns, so symmetric objects give
/// symmetric images. Lattice column i, row j. Images are windows of the lattice.

#include <array>
#include <cstdint>
#include <vector>

#include "grasp/core/geometry.h"
#include "grasp/core/status.h"

namespace grasp {

/// How O holds the object.
enum class Coverage {
  kBinary,  ///< the paper's: 1 where the pixel centre is inside the object
  kArea,    ///< fraction of the pixel's area inside the object (supersampled); default
};

struct RasterParams {
  double resolution_mm = 0.5;  ///< pixel size, mm/px
  Coverage coverage = Coverage::kArea;
  int supersample = 16;  ///< samples per pixel side for kArea (coverage levels = supersample^2)
  Problem validate() const;
};

/// Pixel value of a pixel wholly inside the object; O holds integers 0..kFull so that
/// sums stay exact. Binary images hold 0 or kFull.
inline constexpr int kFull = 256;

/// A window of the lattice: columns [i0, i0 + width), rows [j0, j0 + height).
struct LatticeWindow {
  int i0 = 0;
  int j0 = 0;
  int width = 0;
  int height = 0;
  bool contains(int i, int j) const {
    return i >= i0 && i < i0 + width && j >= j0 && j < j0 + height;
  }
};

/// Lattice coordinate of pixel centre i (mm): (i + 0.5) * res.
inline double lattice_center(int i, double res) { return (i + 0.5) * res; }

/// The rows of a convex quad and, per row, the columns whose centres lie inside it (closed).
/// This one function decides pixel membership for every implementation (literal and fast), so
/// their counts agree exactly by construction.
struct QuadSpans {
  int j_begin = 0;            ///< first row
  std::vector<int> lo, hi;    ///< per row j_begin + k: columns [lo[k], hi[k]], empty if lo > hi
};
void quad_spans(const std::array<Vec2, 4>& quad, double res, QuadSpans& out);

/// A convex quad made ready for row spans: per edge its lower end and slope dx/dy.
struct PreparedQuad {
  std::array<Vec2, 4> p;        ///< edge start points
  std::array<double, 4> slope;  ///< dx/dy of edge e, 0 for a horizontal edge
  std::array<double, 4> ylo, yhi;
  std::array<bool, 4> flat;     ///< horizontal edge
  double ymin = 0, ymax = 0;
  explicit PreparedQuad(const std::array<Vec2, 4>& quad);
};

/// Rows [j0, j1] of a quad (pixel centres within its y range); empty when j0 > j1.
void quad_rows(const PreparedQuad& quad, double res, int& j0, int& j1);
/// Columns [lo, hi] of row j of a quad; empty when lo > hi.
void quad_row_span(const PreparedQuad& quad, double res, int j, int& lo, int& hi);

/// Calls f(j, lo, hi) for every row j in [row_min, row_max] of the quad with a non-empty span
/// (same membership as quad_spans, without allocating).
template <typename F>
void for_each_span(const std::array<Vec2, 4>& quad, double res, F&& f, int row_min = -(1 << 30),
                   int row_max = (1 << 30)) {
  const PreparedQuad q(quad);
  int j0, j1;
  quad_rows(q, res, j0, j1);
  if (j0 < row_min) j0 = row_min;
  if (j1 > row_max) j1 = row_max;
  for (int j = j0; j <= j1; ++j) {
    int lo, hi;
    quad_row_span(q, res, j, lo, hi);
    if (lo <= hi) f(j, lo, hi);
  }
}

/// O: the object rasterised on a lattice window that covers it with a margin of 1 px.
struct ObjectImage {
  double resolution_mm = 0.5;
  Coverage coverage = Coverage::kArea;
  LatticeWindow window;
  std::vector<uint16_t> value;     ///< row-major, 0..kFull
  std::vector<int32_t> row_prefix; ///< per row, width + 1 running sums of value
  int64_t total() const;
  int at(int i, int j) const {  ///< 0 outside the window
    if (!window.contains(i, j)) return 0;
    return value[static_cast<size_t>((j - window.j0) * window.width + (i - window.i0))];
  }
  /// Sum of value over columns [lo, hi] of row j, clipped to the window.
  int64_t row_sum(int j, int lo, int hi) const;
};

/// Rasterises poly (object frame, mm) into O. Errors for an invalid RasterParams or an image
/// over max_pixels.
Result<ObjectImage> rasterize(const Polygon& poly, const RasterParams& params,
                              int64_t max_pixels = 64'000'000);

}  // namespace grasp
