#pragma once
// Test fixtures: shapes generated here (mm, centred near the origin) and a threaded executor.

#include <algorithm>
#include <atomic>
#include <functional>
#include <random>
#include <thread>
#include <vector>

#include "grasp/core/geometry.h"
#include "grasp/core/search.h"

namespace grasp::testing {

inline Polygon disc(double diameter, int n = 256) {
  Polygon p;
  for (int k = 0; k < n; ++k) p.push_back((diameter / 2) * unit_deg(360.0 * k / n));
  return p;
}
inline Polygon ellipse(double a, double b, int n = 256) {
  Polygon p;
  for (int k = 0; k < n; ++k) {
    const Vec2 u = unit_deg(360.0 * k / n);
    p.push_back({a / 2 * u.x, b / 2 * u.y});
  }
  return p;
}
inline Polygon half_disc(double diameter, int n = 128) {
  Polygon p;
  for (int k = 0; k <= n; ++k) p.push_back((diameter / 2) * unit_deg(180.0 * k / n));
  return p;
}
inline Polygon rectangle(double w, double h) {
  return {{-w / 2, -h / 2}, {w / 2, -h / 2}, {w / 2, h / 2}, {-w / 2, h / 2}};
}
inline Polygon triangle(double side) {
  return {{-side / 2, -side * 0.2887}, {side / 2, -side * 0.2887}, {0, side * 0.5774}};
}
inline Polygon rounded_square(double side, double radius, int per_corner = 16) {
  Polygon p;
  const double c = side / 2 - radius;
  const Vec2 centres[4] = {{c, c}, {-c, c}, {-c, -c}, {c, -c}};
  for (int q = 0; q < 4; ++q) {
    for (int k = 0; k <= per_corner; ++k) {
      p.push_back(centres[q] + radius * unit_deg(90.0 * q + 90.0 * k / per_corner));
    }
  }
  return p;
}
/// A random star-shaped polygon of mean radius r (mm).
inline Polygon random_blob(std::mt19937& rng, double r, int n = 24) {
  std::uniform_real_distribution<double> f(0.7, 1.2);
  Polygon p;
  for (int k = 0; k < n; ++k) p.push_back((r * f(rng)) * unit_deg(360.0 * k / n));
  return p;
}

/// parallel_for on `threads` std::threads, each index run exactly once.
inline Executor thread_executor(int threads) {
  return [threads](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads));
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&] {
        for (std::size_t k; (k = next.fetch_add(1)) < n;) body(k);
      });
    }
    for (auto& th : pool) th.join();
  };
}

}  // namespace grasp::testing
