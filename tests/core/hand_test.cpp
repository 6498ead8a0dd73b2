#include "grasp/core/hand.h"

#include <gtest/gtest.h>

#include <cmath>

namespace grasp {
namespace {

void expect_near(Vec2 a, Vec2 b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
}

TEST(Hand, DefaultsValidateAndNameLinksByPaperNumber) {
  HandModel hand;
  EXPECT_FALSE(hand.validate().has_value());
  EXPECT_STREQ(link_name(0), "index_distal");
  EXPECT_STREQ(link_name(3), "palm");
  EXPECT_STREQ(link_name(5), "thumb_proximal");
  EXPECT_DOUBLE_EQ(hand.index_length_mm(), 90.0);
  EXPECT_DOUBLE_EQ(hand.thumb_length_mm(), 65.0);
}

TEST(Hand, ValidateNamesTheBadField) {
  HandModel hand;
  hand.link_length_mm[2] = -5;
  auto p = hand.validate();
  ASSERT_TRUE(p.has_value());
  EXPECT_NE(p->message.find("index_proximal"), std::string::npos);
  hand = HandModel{};
  hand.strip_mm = NAN;
  EXPECT_TRUE(hand.validate().has_value());
  hand = HandModel{};
  hand.joint_min_deg[4] = 50;
  hand.joint_max_deg[4] = 10;
  EXPECT_TRUE(hand.validate().has_value());
}

TEST(Hand, FlatHandIsOneStraightLineFacingTheApproach) {
  HandModel hand;
  HandPose pose;
  pose.palm = {0, -40};
  pose.palm_angle_deg = 90;  // palm faces +y
  const auto links = place_links(hand, pose);
  const double h = hand.strip_mm;
  // Palm axis is h behind the inner surface; its centre is the inner-surface midpoint - h d.
  expect_near(links[kPalm].center(), {0, -40 - h});
  expect_near(links[kPalm].normal, {0, 1});
  // Index finger continues the palm toward t = rot90(d) = (-1, 0); thumb toward +x.
  expect_near(links[2].base, {-40, -40 - h});
  expect_near(links[2].dir, {-1, 0});
  expect_near(links[0].base + 20.0 * links[0].dir, {-40 - 90, -40 - h});
  expect_near(links[5].base, {40, -40 - h});
  expect_near(links[4].base + 30.0 * links[4].dir, {40 + 65, -40 - h});
  for (const LinkFrame& f : links) expect_near(f.normal, {0, 1});  // every inner strip faces +y
}

TEST(Hand, FlexionTurnsFingersTowardEachOther) {
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 0;  // faces +x, t = +y: index at +y, thumb at -y
  pose.joint_deg[2] = 90;
  pose.joint_deg[5] = 90;
  const auto links = place_links(hand, pose);
  expect_near(links[2].dir, {1, 0});  // proximal links stand along the approach
  expect_near(links[5].dir, {1, 0});
  expect_near(links[2].normal, {0, -1});  // and face each other
  expect_near(links[5].normal, {0, 1});
  pose.joint_deg[1] = 90;
  pose.joint_deg[4] = 90;
  const auto curled = place_links(hand, pose);
  expect_near(curled[1].dir, {0, -1});  // index middle points at the thumb
  expect_near(curled[4].dir, {0, 1});   // thumb distal points at the index
}

TEST(Hand, StripsAreRectanglesOfDepthH) {
  HandModel hand;
  HandPose pose;
  pose.palm_angle_deg = 33;
  pose.joint_deg = {10, 20, 30, 0, 40, 50};
  for (const LinkFrame& f : place_links(hand, pose)) {
    EXPECT_NEAR(norm(f.inner[1] - f.inner[0]), f.length_mm, 1e-9);
    EXPECT_NEAR(norm(f.inner[2] - f.inner[1]), hand.strip_mm, 1e-9);
    EXPECT_NEAR(dot(f.inner[3] - f.base, f.normal), hand.strip_mm, 1e-9);
    EXPECT_NEAR(dot(f.outer[3] - f.base, f.normal), -hand.strip_mm, 1e-9);
  }
}

TEST(Hand, ReachIsTheChainBeyondTheJoint) {
  HandModel hand;
  EXPECT_DOUBLE_EQ(joint_reach_mm(hand, 2), 90 + hand.strip_mm);
  EXPECT_DOUBLE_EQ(joint_reach_mm(hand, 0), 20 + hand.strip_mm);
  EXPECT_DOUBLE_EQ(joint_reach_mm(hand, 5), 65 + hand.strip_mm);
}

}  // namespace
}  // namespace grasp
