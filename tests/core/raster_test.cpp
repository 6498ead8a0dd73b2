#include "grasp/core/raster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "shapes.h"

namespace grasp {
namespace {

using testing::disc;
using testing::rectangle;

double image_area_mm2(const ObjectImage& img) {
  return static_cast<double>(img.total()) / kFull * img.resolution_mm * img.resolution_mm;
}

TEST(Raster, AreaCoverageMatchesPolygonArea) {
  const Polygon p = disc(60);
  auto img = rasterize(p, {});
  ASSERT_TRUE(img.ok());
  // 16x16 supersampling: error well under a pixel row along the perimeter.
  EXPECT_NEAR(image_area_mm2(*img), std::abs(signed_area(p)), 0.5);
}

// Brute force: how many of pixel (i, j)'s S x S sub-sample centres lie inside poly (even-odd).
int inside_samples(const Polygon& poly, int i, int j, int S, double res) {
  int n = 0;
  for (int b = 0; b < S; ++b) {
    for (int a = 0; a < S; ++a) {
      const double x = (i * S + a + 0.5) / S * res, y = (j * S + b + 0.5) / S * res;
      bool in = false;
      for (size_t k = 0; k < poly.size(); ++k) {
        const Vec2 p = poly[k], q = poly[(k + 1) % poly.size()];
        if ((p.y > y) == (q.y > y)) continue;
        if (p.x + (y - p.y) * (q.x - p.x) / (q.y - p.y) < x) in = !in;
      }
      n += in;
    }
  }
  return n;
}

TEST(Raster, EveryPixelCountsTheSubSamplesInsideThePolygon) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> radius(2, 9);
  for (const int S : {1, 4, 16}) {
    for (int shape = 0; shape < 4; ++shape) {
      Polygon poly;  // a random star of 5-24 vertices, 2-9 mm from the origin
      const int n = 5 + shape * 6;
      for (int k = 0; k < n; ++k) poly.push_back(radius(rng) * unit_deg(360.0 * k / n + shape));
      RasterParams rp;
      rp.supersample = S;
      auto img = rasterize(poly, rp);
      ASSERT_TRUE(img.ok());
      const LatticeWindow& w = img->window;
      int partial = 0;
      for (int j = w.j0; j < w.j0 + w.height; ++j) {
        for (int i = w.i0; i < w.i0 + w.width; ++i) {
          const int want = inside_samples(poly, i, j, S, rp.resolution_mm) * (kFull / (S * S));
          ASSERT_EQ(img->at(i, j), want)
              << "S " << S << " shape " << shape << " at " << i << ", " << j;
          partial += want > 0 && want < kFull;
        }
      }
      if (S > 1) {
        EXPECT_GT(partial, 20);  // the edge pixels are partly covered
      }
    }
  }
}

TEST(Raster, BinaryImageHoldsOnlyEmptyOrFull) {
  RasterParams rp;
  rp.coverage = Coverage::kBinary;
  auto img = rasterize(disc(40), rp);
  ASSERT_TRUE(img.ok());
  for (uint16_t v : img->value) EXPECT_TRUE(v == 0 || v == kFull);
  EXPECT_NEAR(image_area_mm2(*img), std::abs(signed_area(disc(40))), 15.0);
}

TEST(Raster, AxisAlignedRectangleIsExact) {
  // Edges on pixel boundaries: every pixel wholly in or out.
  auto img = rasterize(rectangle(20, 10), {});
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->total(), int64_t{40} * 20 * kFull);
  EXPECT_EQ(img->at(0, 0), kFull);
  EXPECT_EQ(img->at(20, 0), 0);
  EXPECT_EQ(img->at(19, 9), kFull);
  EXPECT_EQ(img->at(-20, -10), kFull);
  EXPECT_EQ(img->at(-21, -10), 0);
}

TEST(Raster, ImageOfAHalfTurnSymmetricShapeIsSymmetric) {
  auto img = rasterize(testing::ellipse(70, 40), {});
  ASSERT_TRUE(img.ok());
  const LatticeWindow& w = img->window;
  for (int j = w.j0; j < w.j0 + w.height; ++j) {
    for (int i = w.i0; i < w.i0 + w.width; ++i) {
      ASSERT_EQ(img->at(i, j), img->at(-1 - i, -1 - j)) << i << "," << j;
    }
  }
}

TEST(Raster, RowSumsEqualPixelSums) {
  auto img = rasterize(disc(30), {});
  ASSERT_TRUE(img.ok());
  for (int j = -35; j < 35; j += 3) {
    int64_t s = 0;
    for (int i = -50; i <= 7; ++i) s += img->at(i, j);
    EXPECT_EQ(img->row_sum(j, -50, 7), s);
  }
}

bool inside_quad(const std::array<Vec2, 4>& q, Vec2 p) {
  double sign = 0;
  for (int e = 0; e < 4; ++e) {
    const double c = cross(q[(e + 1) % 4] - q[e], p - q[e]);
    if (std::abs(c) < 1e-9) continue;  // on an edge: ambiguous, skip below
    if (sign == 0) sign = c;
    if (c * sign < 0) return false;
  }
  return true;
}

// The estimate-plus-fix-up rounding to the lattice gives the exact answer, also for values on
// and next to pixel centres, where the fast path must hand over to the exact comparisons.
TEST(Raster, LatticeRoundingIsExactOnAndNearPixelCentres) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-500, 500);
  std::uniform_int_distribution<int> pick(-2000, 2000);
  for (double res : {0.5, 0.25, 0.1, 1.0 / 3.0}) {
    const double inv = 1.0 / res;
    for (int trial = 0; trial < 20000; ++trial) {
      double v = u(rng);
      if (trial % 2 == 1) {  // on a centre, or one ulp either side of it
        v = lattice_center(pick(rng), res);
        if (trial % 3 == 0) v = std::nextafter(v, 1e9);
        if (trial % 3 == 1) v = std::nextafter(v, -1e9);
      }
      const int a = first_at_or_above(v, res, inv);
      ASSERT_GE(lattice_center(a, res), v) << v;
      ASSERT_LT(lattice_center(a - 1, res), v) << v;
      const int b = last_at_or_below(v, res, inv);
      ASSERT_LE(lattice_center(b, res), v) << v;
      ASSERT_GT(lattice_center(b + 1, res), v) << v;
    }
  }
}

// Skipping blocks of lines whose box holds no object leaves every sum as it was.
TEST(Raster, SkippingEmptyBlocksKeepsStripSums) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-40, 40), ang(0, 360);
  auto img = rasterize(disc(50), {});
  ASSERT_TRUE(img.ok());
  const double res = img->resolution_mm, inv = 1.0 / res;
  int skipped_any = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec2 base{u(rng), u(rng)};
    const Vec2 d = unit_deg(ang(rng)), n = rot90(d);
    const double len = 10 + std::abs(u(rng)), h = 3;
    const std::array<Vec2, 4> q = {base, base + len * d, base + len * d + h * n, base + h * n};
    int64_t all = 0, some = 0;
    auto sum = [&](int64_t& into) {
      return [&](int line, int lo, int hi, bool cols) {
        into += cols ? img->col_sum(line, lo, hi) : img->row_sum(line, lo, hi);
      };
    };
    for_each_run(q, res, sum(all));
    bool skipped = false;
    for_each_run_skipping(
        q, res, sum(some), [&](int a, int b, double lo_mm, double hi_mm, bool cols) {
          const int lo = first_at_or_above(lo_mm, res, inv), hi = last_at_or_below(hi_mm, res, inv);
          const bool empty =
              lo > hi || (cols ? img->box_sum(a, b, lo, hi) : img->box_sum(lo, hi, a, b)) == 0;
          skipped = skipped || empty;
          return empty;
        });
    ASSERT_EQ(some, all) << trial;
    skipped_any += skipped;
  }
  EXPECT_GT(skipped_any, 200);  // the test exercises skipping
}

TEST(Raster, QuadSpansHoldExactlyThePixelCentresInside) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-10, 10), ang(0, 360);
  QuadSpans spans;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec2 base{u(rng), u(rng)};
    const Vec2 d = unit_deg(ang(rng)), n = rot90(d);
    const double len = 5 + std::abs(u(rng)), h = 3;
    const std::array<Vec2, 4> q = {base, base + len * d, base + len * d + h * n, base + h * n};
    quad_spans(q, 0.5, spans);
    for (int j = -60; j < 60; ++j) {
      for (int i = -60; i < 60; ++i) {
        const Vec2 c{lattice_center(i, 0.5), lattice_center(j, 0.5)};
        const int r = j - spans.j_begin;
        const bool in_span = r >= 0 && r < static_cast<int>(spans.lo.size()) &&
                             i >= spans.lo[static_cast<size_t>(r)] &&
                             i <= spans.hi[static_cast<size_t>(r)];
        ASSERT_EQ(in_span, inside_quad(q, c)) << trial << " " << i << "," << j;
      }
    }
  }
}

// Found by tests/fuzz/fuzz_raster (corpus crash-sliver-between-rows): a sliver between two rows
// of pixel centres has no edge crossing at all; the scanline loop then offset a null pointer
// (UBSan under the asan preset). It is an empty image, not undefined behaviour.
TEST(Raster, SliverBetweenPixelRowsIsEmpty) {
  RasterParams p;
  p.resolution_mm = 1.0;
  p.coverage = Coverage::kBinary;
  const auto img = rasterize({{-5, 0.1}, {5, 0.1}, {5, 0.4}, {-5, 0.4}}, p);
  ASSERT_TRUE(img.ok());
  EXPECT_EQ(img->total(), 0);
}

TEST(Raster, RefusesBadParamsAndHugeImages) {
  RasterParams rp;
  rp.resolution_mm = 0;
  EXPECT_FALSE(rasterize(disc(60), rp).ok());
  rp = {};
  rp.supersample = 3;
  EXPECT_FALSE(rasterize(disc(60), rp).ok());
  auto big = rasterize(disc(60), {}, 1000);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("coarser"), std::string::npos);
}

}  // namespace
}  // namespace grasp
