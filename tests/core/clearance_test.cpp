// ClearanceMap (core/src/clearance.h, private): the step control's lower bound of the distance to
// the object. Its lookup has a fast path (a multiplication by 1 / res) and an exact one (a
// division, both sides of a pixel border): these tests hold the two to the same answers.

#include "clearance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shapes.h"

namespace grasp {
namespace {

// Brute force: Euclidean distance from p to the nearest pixel centre holding object.
double nearest_object_centre_mm(const ObjectImage& img, Vec2 p) {
  double best = std::numeric_limits<double>::infinity();
  const LatticeWindow& w = img.window;
  for (int j = w.j0; j < w.j0 + w.height; ++j) {
    for (int i = w.i0; i < w.i0 + w.width; ++i) {
      if (img.at(i, j) == 0) continue;
      const Vec2 c{lattice_center(i, img.resolution_mm), lattice_center(j, img.resolution_mm)};
      best = std::min(best, norm(p - c));
    }
  }
  return best;
}

TEST(Clearance, IsALowerBoundOfTheDistanceToTheObject) {
  auto img = rasterize(testing::half_disc(50), {});
  ASSERT_TRUE(img.ok());
  const double margin = 20;
  const ClearanceMap map(*img, margin);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-50, 50);
  int positive = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec2 p{u(rng), u(rng)};
    const double c = map.at(p);
    EXPECT_GE(c, 0.0);
    EXPECT_LE(c, margin);
    EXPECT_LE(c, nearest_object_centre_mm(*img, p) + 1e-9) << p.x << ", " << p.y;
    positive += c > 0;
  }
  EXPECT_GT(positive, 100);  // not vacuous: most points lie off the object
}

// Brute force: the 3-4 chamfer distance (in thirds of a pixel) from pixel (i, j) to the nearest
// pixel holding object in any of the images.
int nearest_chamfer(const std::vector<const ObjectImage*>& images, int i, int j) {
  int best = std::numeric_limits<int>::max();
  for (const ObjectImage* img : images) {
    const LatticeWindow& w = img->window;
    for (int b = w.j0; b < w.j0 + w.height; ++b) {
      for (int a = w.i0; a < w.i0 + w.width; ++a) {
        if (img->at(a, b) == 0) continue;
        const int di = std::abs(a - i), dj = std::abs(b - j);
        best = std::min(best, 4 * std::min(di, dj) + 3 * (std::max(di, dj) - std::min(di, dj)));
      }
    }
  }
  return best;
}

TEST(Clearance, EveryPixelHoldsTheChamferDistanceToTheNearestObjectOrObstaclePixel) {
  auto img = rasterize(testing::triangle(16), {});
  Polygon far = testing::rectangle(4, 6);
  for (Vec2& v : far) v = v + Vec2{14, -3};
  auto obstacle = rasterize(far, {});
  ASSERT_TRUE(img.ok() && obstacle.ok());
  const double res = img->resolution_mm, margin = 6;
  for (const bool with_obstacle : {false, true}) {
    const ClearanceMap map(*img, margin, with_obstacle ? &*obstacle : nullptr);
    std::vector<const ObjectImage*> seeds = {&*img};
    if (with_obstacle) seeds.push_back(&*obstacle);
    const LatticeWindow& w = img->window;
    const int m = static_cast<int>(std::ceil(margin / res));
    int checked = 0, between = 0;
    for (int j = w.j0 - m; j < w.j0 + w.height + m; ++j) {
      for (int i = w.i0 - m; i < w.i0 + w.width + m; ++i) {
        const double chamfer_mm = nearest_chamfer(seeds, i, j) / 3.0 * res;
        const double want = std::min(margin, std::max(0.0, chamfer_mm / 1.06 - 0.75 * res));
        const double got = map.at({lattice_center(i, res), lattice_center(j, res)});
        ASSERT_NEAR(got, want, 1e-5) << i << ", " << j << (with_obstacle ? " obstacle" : "");
        ++checked;
        between += got > 0 && got < margin;
      }
    }
    EXPECT_GT(checked, 1000);
    EXPECT_GT(between, 300);  // not vacuous: most pixels lie between the object and the margin
  }
}

TEST(Clearance, BorderPointsTakeTheSmallerSideAndInteriorPointsTheirPixel) {
  auto img = rasterize(testing::triangle(50), {});
  ASSERT_TRUE(img.ok());
  const double res = img->resolution_mm;
  const ClearanceMap map(*img, 20);
  const double e = 1e-6 * res;
  int differ = 0;
  for (int j = -70; j <= 70; j += 3) {
    for (int i = -70; i <= 70; i += 3) {
      const Vec2 centre{lattice_center(i, res), lattice_center(j, res)};
      const double v = map.at(centre);
      // Anywhere strictly inside the pixel, and just off its centre (fast path either way).
      EXPECT_EQ(map.at({centre.x + 0.49 * res, centre.y - 0.49 * res}), v);
      EXPECT_EQ(map.at({centre.x - e, centre.y + e}), v);
      // Its right border (x = (i + 1) res) and top-right corner: the smaller side.
      const double bx = (i + 1) * res, by = (j + 1) * res;
      const double right = map.at({centre.x + res, centre.y});
      EXPECT_EQ(map.at({bx, centre.y}), std::min(v, right)) << i << ", " << j;
      const double up = map.at({centre.x, centre.y + res});
      const double diag = map.at({centre.x + res, centre.y + res});
      EXPECT_EQ(map.at({bx, by}), std::min(std::min(v, right), std::min(up, diag)))
          << i << ", " << j;
      differ += v != right;
    }
  }
  EXPECT_GT(differ, 50);  // the borders separate different values
}

TEST(Clearance, IsSymmetricUnderAHalfTurnForASymmetricObject) {
  auto img = rasterize(testing::rectangle(40, 24), {});
  ASSERT_TRUE(img.ok());
  const ClearanceMap map(*img, 20);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-45, 45);
  for (int k = 0; k < 400; ++k) {
    // Quarter-pixel points hit borders and corners; random ones the interiors.
    const Vec2 p =
        k % 2 ? Vec2{u(rng), u(rng)} : Vec2{std::round(u(rng) * 8) / 8, std::round(u(rng) * 8) / 8};
    EXPECT_EQ(map.at(p), map.at(-1.0 * p)) << p.x << ", " << p.y;
  }
}

}  // namespace
}  // namespace grasp
