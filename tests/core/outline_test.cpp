#include "grasp/core/outline.h"

#include <gtest/gtest.h>

#include <cmath>

#include "shapes.h"

namespace grasp {
namespace {

/// The palm (80 mm) under a 20 x 20 square centred at the origin, its inner face `depth_mm`
/// inside the square's bottom edge, the square over palm s = [20, 40].
std::array<LinkFrame, kLinkCount> palm_under_square(double depth_mm) {
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 90;  // faces +y
  pose.palm = {-10, -10 + depth_mm};
  return place_links(hand, pose);
}

TEST(Outline, ContainsByEvenOdd) {
  const Outline o(testing::rectangle(20, 10));
  EXPECT_TRUE(o.contains({0, 0}));
  EXPECT_TRUE(o.contains({9.9, 4.9}));
  EXPECT_FALSE(o.contains({10.1, 0}));
  EXPECT_FALSE(o.contains({0, -5.1}));
  const Outline disc(testing::disc(60, 720));
  int inside = 0;
  for (int k = 0; k < 100; ++k) inside += disc.contains((29.0 * k / 100) * unit_deg(7.0 * k));
  EXPECT_EQ(inside, 100);
  EXPECT_FALSE(disc.contains({21.3, 21.3}));  // 30.1 mm from the centre
}

TEST(Outline, AFirmContactMeasuresTheFace) {
  const Outline o(testing::rectangle(20, 20));
  const Contacts c = measure_contacts(o, palm_under_square(1.0), 3.0, 0.25);
  ASSERT_TRUE(c[kPalm].has_value());
  const Contact& p = *c[kPalm];
  EXPECT_NEAR(p.center.x, 0.0, 1e-9);
  EXPECT_NEAR(p.center.y, -9.0, 1e-9);  // on the link's inner face
  EXPECT_NEAR(p.length_mm, 20.0, 1e-9);
  EXPECT_NEAR(p.l_mid_mm, 10.0, 1e-9);  // s_c = 30 on an 80 mm palm centred at s = 40
  EXPECT_NEAR(p.area_mm2, 20.0, 1e-9);
  EXPECT_NEAR(p.depth_mm, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(p.weight, 1.0);
  EXPECT_NEAR(p.s_begin_mm, 20.0, 1e-9);
  EXPECT_NEAR(p.s_end_mm, 40.0, 1e-9);
  for (int n : {0, 1, 2, 4, 5}) EXPECT_FALSE(c[static_cast<size_t>(n)].has_value()) << n;
  EXPECT_TRUE(touches_palm(c));
  EXPECT_FALSE(enveloping(c));
}

TEST(Outline, NoContactShallowerThanTheContactDepthAndARampToTwice) {
  const Outline o(testing::rectangle(20, 20));
  EXPECT_FALSE(measure_contacts(o, palm_under_square(0.2), 3.0, 0.25)[kPalm].has_value());
  EXPECT_FALSE(measure_contacts(o, palm_under_square(0.25), 3.0, 0.25)[kPalm].has_value());
  const auto half = measure_contacts(o, palm_under_square(0.375), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(half.has_value());
  EXPECT_NEAR(half->weight, 0.5, 1e-9);
  EXPECT_NEAR(half->length_mm, 10.0, 1e-9);  // 20 mm at weight 0.5
  EXPECT_NEAR(half->area_mm2, 20 * 0.375, 1e-9);
  const auto full = measure_contacts(o, palm_under_square(0.5), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(full.has_value());
  EXPECT_NEAR(full->weight, 1.0, 1e-9);
}

TEST(Outline, ATiltedEdgePressesOnlyWhereItIsDeep) {
  // The square turned by 2°: its bottom edge enters the palm's strip as a wedge, deep at one end.
  Polygon sq = testing::rectangle(20, 20);
  for (Vec2& v : sq) v = rotate(v, unit_deg(2.0));
  const Outline o(sq);
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 90;
  const double low = -10.0 * std::cos(2.0 * M_PI / 180) - 10.0 * std::sin(2.0 * M_PI / 180);
  pose.palm = {-10, low + 0.6};  // the lowest corner 0.6 mm inside the face
  const auto c = measure_contacts(o, place_links(hand, pose), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->depth_mm, 0.6, 1e-6);
  // Depth falls by tan 2° = 0.0349 per mm from the corner: w > 0 for 0.35 / 0.0349 = 10.0 mm.
  EXPECT_NEAR(c->s_end_mm - c->s_begin_mm, 0.35 / std::tan(2.0 * M_PI / 180), 0.05);
  EXPECT_LT(c->length_mm, 10.1);
  EXPECT_GT(c->length_mm, 5.0);
}

TEST(Outline, AnObjectThroughTheAxisFillsTheStrip) {
  const Outline o(testing::rectangle(20, 20));
  // The palm's axis 2 mm inside the square: the strip is full over the square's width.
  const auto c = measure_contacts(o, palm_under_square(5.0), 3.0, 0.25)[kPalm];
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->depth_mm, 3.0, 1e-9);
  EXPECT_NEAR(c->area_mm2, 60.0, 1e-9);
  EXPECT_NEAR(c->length_mm, 20.0, 1e-9);
}

TEST(Outline, StripSegmentsCarryTheInwardNormal) {
  const Outline o(testing::rectangle(20, 20));
  const auto links = palm_under_square(1.0);
  const LinkFrame& f = links[kPalm];
  const auto segs = o.clip_to_strip(f.base, f.dir, f.normal, f.length_mm, 0.0, 3.0);
  ASSERT_FALSE(segs.empty());
  bool bottom = false;
  for (const StripSegment& g : segs) {
    if (std::abs(g.a.y - 1.0) < 1e-9 && std::abs(g.b.y - 1.0) < 1e-9) {
      bottom = true;
      EXPECT_NEAR(g.inward.x, 0.0, 1e-12);
      EXPECT_NEAR(g.inward.y, 1.0, 1e-12);  // into the square, along the palm's push
    }
  }
  EXPECT_TRUE(bottom);
}

}  // namespace
}  // namespace grasp
