#pragma once
/// Trays of parts for the clutter tests and benches: MPEG-7 silhouettes traced with grasp::vision
/// and fit to a size, laid out on a grid or at random with known gaps between bounding boxes.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "camera_capture.h"
#include "grasp/core/geometry.h"
#include "grasp/vision/image.h"

namespace grasp::testing {

/// Part `stride * k + first` of the sorted silhouettes of dir for k < count, each traced and fit
/// so its longer side is fit_mm (vision::ImageOptions::fit_mm); names beside. Empty when the
/// folder is absent. Parts that do not trace are skipped (the next one is taken).
inline std::vector<std::pair<std::string, Polygon>> silhouette_parts(
    const std::filesystem::path& dir, std::size_t first, std::size_t stride, std::size_t count,
    double fit_mm) {
  std::vector<std::pair<std::string, Polygon>> out;
  const auto files = list_silhouettes(dir);
  for (std::size_t k = first; k < files.size() && out.size() < count; k += stride) {
    std::ifstream in(files[k], std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    vision::ImageOptions o;
    o.fit_mm = fit_mm;
    auto obj = vision::extract_object(bytes, "image/png", o);
    if (obj.ok()) out.emplace_back(files[k].filename().string(), obj->polygon_mm);
  }
  return out;
}

inline Polygon shifted(const Polygon& p, Vec2 d) {
  Polygon out;
  out.reserve(p.size());
  for (const Vec2& v : p) out.push_back(v + d);
  return out;
}

inline Polygon turned(const Polygon& p, double deg) {
  const Vec2 cs = unit_deg(deg);
  Polygon out;
  out.reserve(p.size());
  for (const Vec2& v : p) out.push_back(rotate(v, cs));
  return out;
}

/// The parts in rows of `cols`, row by row: gap_mm between the bounding boxes of neighbours in a
/// row, and between a row's lowest box bottom and the next row's highest box top.
inline std::vector<Polygon> grid_tray(const std::vector<Polygon>& parts, int cols, double gap_mm) {
  std::vector<Polygon> out;
  double y = 0;
  for (std::size_t r = 0; r * static_cast<std::size_t>(cols) < parts.size(); ++r) {
    double x = 0, height = 0;
    for (int c = 0; c < cols; ++c) {
      const std::size_t k = r * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c);
      if (k >= parts.size()) break;
      const Box b = bounding_box(parts[k]);
      out.push_back(shifted(parts[k], {x - b.min.x, y - b.min.y}));
      x += (b.max.x - b.min.x) + gap_mm;
      height = std::max(height, b.max.y - b.min.y);
    }
    y += height + gap_mm;
  }
  return out;
}

/// A random layout: each part turned by a random angle, then placed in rows of `cols` as
/// grid_tray does but with every gap drawn from [gap_lo, gap_hi] mm and every part moved up or
/// down within its row by up to the slack its row's tallest part leaves. Seeded: the same tray
/// every run.
inline std::vector<Polygon> random_tray(const std::vector<Polygon>& parts, int cols, double gap_lo,
                                        double gap_hi, unsigned seed) {
  std::mt19937 rng(seed);
  const auto u = [&] { return static_cast<double>(rng()) / 4294967296.0; };
  std::vector<Polygon> turned_parts;
  turned_parts.reserve(parts.size());
  for (const Polygon& p : parts) turned_parts.push_back(turned(p, 360.0 * u()));
  std::vector<Polygon> out;
  double y = 0;
  for (std::size_t r = 0; r * static_cast<std::size_t>(cols) < turned_parts.size(); ++r) {
    const std::size_t begin = r * static_cast<std::size_t>(cols);
    const std::size_t end = std::min(turned_parts.size(), begin + static_cast<std::size_t>(cols));
    double height = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const Box b = bounding_box(turned_parts[k]);
      height = std::max(height, b.max.y - b.min.y);
    }
    double x = 0;
    for (std::size_t k = begin; k < end; ++k) {
      const Box b = bounding_box(turned_parts[k]);
      const double slack = height - (b.max.y - b.min.y);
      out.push_back(shifted(turned_parts[k], {x - b.min.x, y + slack * u() - b.min.y}));
      x += (b.max.x - b.min.x) + gap_lo + (gap_hi - gap_lo) * u();
    }
    y += height + gap_lo + (gap_hi - gap_lo) * u();
  }
  return out;
}

/// Every part of the tray but part k: its obstacles.
inline std::vector<Polygon> others(const std::vector<Polygon>& tray, std::size_t k) {
  std::vector<Polygon> out;
  for (std::size_t j = 0; j < tray.size(); ++j) {
    if (j != k) out.push_back(tray[j]);
  }
  return out;
}

}  // namespace grasp::testing
