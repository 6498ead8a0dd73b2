#include "grasp/vision/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <vector>

namespace grasp::vision {
namespace {

/// A camera tilted over the table: pixels -> mm with perspective.
Homography tilted() {
  return {{0.21, 0.03, -12.0, -0.02, 0.25, -8.0, 1.1e-4, -6.0e-5, 1.0}};
}

TEST(Camera, ApplyAndInverseRoundTrip) {
  const Homography h = tilted();
  const Homography back = inverse(h);
  for (Vec2 p : {Vec2{0, 0}, Vec2{640, 0}, Vec2{640, 480}, Vec2{17.25, 311.5}}) {
    const Vec2 q = back.apply(h.apply(p));
    EXPECT_NEAR(q.x, p.x, 1e-9);
    EXPECT_NEAR(q.y, p.y, 1e-9);
  }
}

TEST(Camera, SquareOnMapsTheOriginAndTurnsTheAxes) {
  // 4 px/mm, plane origin at pixel (100, 200), its +x axis 30° counter-clockwise on the screen.
  const Homography h = square_on(4, {100, 200}, 30);
  const Vec2 o = h.apply({100, 200});
  EXPECT_NEAR(o.x, 0, 1e-12);
  EXPECT_NEAR(o.y, 0, 1e-12);
  // 40 px along the plane's +x: (cos 30°, -sin 30°) on the screen (y down) -> (10, 0) mm.
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const Vec2 x = h.apply({100 + 40 * c, 200 - 40 * s});
  EXPECT_NEAR(x.x, 10, 1e-12);
  EXPECT_NEAR(x.y, 0, 1e-12);
  // A quarter turn further (up on the screen at 0°) is the plane's +y.
  const Vec2 y = h.apply({100 - 40 * s, 200 - 40 * c});
  EXPECT_NEAR(y.x, 0, 1e-12);
  EXPECT_NEAR(y.y, 10, 1e-12);
  EXPECT_NEAR(pixels_per_mm_at(h, {3, 9}), 4, 1e-12);
  EXPECT_NEAR(normalised_condition(h, 640, 480), 1, 1e-9);
  EXPECT_FALSE(homography_fault(h, 640, 480));
}

TEST(Camera, TheSameMapScaledIsTheSameMap) {
  Homography h = tilted();
  Homography k = h;
  for (double& v : k.h) v *= -3.5;
  EXPECT_NEAR(normalised_condition(h, 640, 480), normalised_condition(k, 640, 480), 1e-9);
  const Homography n = normalised(k, {320, 240});
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(n.h[i], h.h[i], 1e-15);
  const Vec2 a = h.apply({5, 7}), b = k.apply({5, 7});
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_NEAR(pixels_per_mm_at(h, {5, 7}), pixels_per_mm_at(k, {5, 7}), 1e-12);
}

TEST(Camera, LocalScaleIsTheJacobiansArea) {
  const Homography h = tilted();
  const Vec2 p{300, 200};
  const double e = 1e-4;
  const Vec2 dx = (1 / (2 * e)) * (h.apply({p.x + e, p.y}) - h.apply({p.x - e, p.y}));
  const Vec2 dy = (1 / (2 * e)) * (h.apply({p.x, p.y + e}) - h.apply({p.x, p.y - e}));
  const double det = dx.x * dy.y - dx.y * dy.x;
  EXPECT_NEAR(pixels_per_mm_at(h, p), 1 / std::sqrt(std::abs(det)), 1e-6);
}

/// The homography through four point pairs (h33 = 1), as findHomography gives for four points.
Homography through(const std::vector<cv::Point2d>& from, const std::vector<cv::Point2d>& to) {
  cv::Mat a(8, 8, CV_64F, cv::Scalar(0)), b(8, 1, CV_64F);
  for (int k = 0; k < 4; ++k) {
    const double x = from[k].x, y = from[k].y, u = to[k].x, v = to[k].y;
    const double ru[8] = {x, y, 1, 0, 0, 0, -u * x, -u * y};
    const double rv[8] = {0, 0, 0, x, y, 1, -v * x, -v * y};
    for (int c = 0; c < 8; ++c) {
      a.at<double>(2 * k, c) = ru[c];
      a.at<double>(2 * k + 1, c) = rv[c];
    }
    b.at<double>(2 * k) = u;
    b.at<double>(2 * k + 1) = v;
  }
  cv::Mat x;
  EXPECT_TRUE(cv::solve(a, b, x, cv::DECOMP_LU));
  Homography h;
  for (int i = 0; i < 8; ++i) h.h[i] = x.at<double>(i);
  h.h[8] = 1;
  return h;
}

TEST(Camera, AHomographyFromMarkedPointsIsAccepted) {
  // Four marked points of a tilted view and their plane coordinates, as a cell calibrates.
  const std::vector<cv::Point2d> px = {{102, 87}, {1810, 140}, {1700, 1010}, {160, 1060}};
  const std::vector<cv::Point2d> mm = {{0, 0}, {400, 0}, {400, 250}, {0, 250}};
  const Homography h = through(px, mm);
  EXPECT_FALSE(homography_fault(h, 1920, 1080)) << *homography_fault(h, 1920, 1080);
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2 q = h.apply({px[k].x, px[k].y});
    EXPECT_NEAR(q.x, mm[k].x, 1e-6);
    EXPECT_NEAR(q.y, mm[k].y, 1e-6);
  }
  EXPECT_LT(normalised_condition(h, 1920, 1080), 3);
}

TEST(Camera, BadMatricesAreNamed) {
  Homography nan = tilted();
  nan.h[4] = std::nan("");
  EXPECT_TRUE(matrix_fault(nan));
  Homography singular = {{1, 2, 3, 2, 4, 6, 0, 0, 1}};
  ASSERT_TRUE(matrix_fault(singular));
  EXPECT_NE(matrix_fault(singular)->find("singular"), std::string::npos);
  EXPECT_TRUE(homography_fault(singular, 100, 100));
  // Nearly singular: a pixel 5000 times longer one way than the other.
  const Homography stretched = {{0.25, 0, 0, 0, 0.25 / 5000, 0, 0, 0, 1}};
  EXPECT_FALSE(matrix_fault(stretched));
  EXPECT_NEAR(normalised_condition(stretched, 400, 400), 5000, 1e-6);
  ASSERT_TRUE(homography_fault(stretched, 400, 400));
  EXPECT_NE(homography_fault(stretched, 400, 400)->find("condition number"), std::string::npos);
  // The horizon through the picture: w = 1 - x / 200 is 0 at x = 200 of a 400 px wide image.
  const Homography horizon = {{0.25, 0, 0, 0, 0.25, 0, -1.0 / 200, 0, 1}};
  ASSERT_TRUE(homography_fault(horizon, 400, 400));
  EXPECT_NE(homography_fault(horizon, 400, 400)->find("horizon"), std::string::npos);
  EXPECT_FALSE(homography_fault(horizon, 150, 400));  // w from 1 to 0.25 over 150 px: accepted
  // w from 1 to 1/20 over the picture: foreshortened too much.
  const Homography oblique = {{0.25, 0, 0, 0, 0.25, 0, -0.95 / 400, 0, 1}};
  ASSERT_TRUE(homography_fault(oblique, 400, 400));
  EXPECT_NE(homography_fault(oblique, 400, 400)->find("across the picture"), std::string::npos);
}

}  // namespace
}  // namespace grasp::vision
