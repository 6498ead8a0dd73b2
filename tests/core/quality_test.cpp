#include "grasp/core/quality.h"

#include <gtest/gtest.h>

#include <cmath>

#include "shapes.h"

namespace grasp {
namespace {

Contact at(double l_mid, double length) {
  Contact c;
  c.l_mid_mm = l_mid;
  c.length_mm = length;
  c.weight = 1;
  return c;
}

TEST(Quality, CentralityIsOneAtTheMiddleAndZeroWithoutContact) {
  HandModel hand;  // L0 = 20 mm: L_mid = 10
  EXPECT_DOUBLE_EQ(centrality(hand, 0, at(0, 5)), 1.0);
  EXPECT_DOUBLE_EQ(centrality(hand, 0, at(5, 5)), 0.5);  // Eq. (2)
  EXPECT_DOUBLE_EQ(centrality(hand, 0, at(10, 5)), 0.0);
  EXPECT_DOUBLE_EQ(centrality(hand, 0, at(25, 5)), 0.0);  // clipped at the link end
  EXPECT_DOUBLE_EQ(centrality(hand, 0, std::nullopt), 0.0);
}

// Worked by hand: L = 20, 25, 45, 80, 30, 35 mm; S_ind = S_th = 0.02/deg, S_p = 0.03/mm
// (round numbers for hand arithmetic, not the defaults).
TEST(Quality, EquationsOneToEightByHand) {
  HandModel hand;
  QualityParams qp;
  qp.s_ind = qp.s_th = 0.02;
  qp.s_p = 0.03;
  Contacts c;
  c[0] = at(2.0, 10.0);  // 1 - 2/10    = 0.8
  c[1] = at(6.25, 8.0);  // 1 - 6.25/12.5 = 0.5
  c[4] = at(3.0, 12.0);  // 1 - 3/15   = 0.8
  c[5] = at(0.0, 6.0);   // 1 - 0      = 1.0
  const std::array<double, kLinkCount> joints = {30, 60, 90, 0, 45, 80};
  const QualityTerms t = quality(hand, joints, c, qp);
  EXPECT_DOUBLE_EQ(t.w[0], 0.8);                    // Eq. (2)
  EXPECT_DOUBLE_EQ(t.w[1], (0.5 + 0.8) / 2);        // Eq. (3)
  EXPECT_DOUBLE_EQ(t.w[2], (0.0 + 0.5 + 0.8) / 3);  // Eq. (4): link 2 has no contact
  EXPECT_DOUBLE_EQ(t.w[4], 0.8);                    // Eq. (7)
  EXPECT_DOUBLE_EQ(t.w[5], (0.8 + 1.0) / 2);        // Eq. (8)
  // Σ w θ (index) = 0.8*30 + 0.65*60 + 0.43333*90 = 24 + 39 + 39 = 102
  EXPECT_NEAR(t.xi_index, std::tanh(0.02 * 102.0), 1e-12);  // Eq. (5)
  // thumb: 0.8*45 + 0.9*80 = 108; contact lengths 12 + 6 = 18 mm
  EXPECT_NEAR(t.xi_thumb, std::tanh(0.02 * 108.0 + 0.03 * 18.0), 1e-12);  // Eq. (6)
  EXPECT_NEAR(t.q, t.xi_index * t.xi_thumb, 1e-15);                       // Eq. (1)
}

TEST(Quality, NoContactGivesZero) {
  HandModel hand;
  const QualityTerms t = quality(hand, {90, 90, 90, 0, 90, 90}, Contacts{}, QualityParams{});
  EXPECT_EQ(t.q, 0.0);
  EXPECT_EQ(t.xi_index, 0.0);
}

TEST(Quality, ThumbPushingModeScoresOnContactLengthAlone) {
  HandModel hand;
  Contacts c;
  c[0] = at(0, 20);
  c[5] = at(17.5, 20);  // at the end of link 5: centrality 0, but 20 mm of contact
  QualityParams qp;
  const QualityTerms t = quality(hand, {60, 0, 0, 0, 0, 0}, c, qp);
  EXPECT_NEAR(t.xi_thumb, std::tanh(qp.s_p * 20.0), 1e-12);
  EXPECT_GT(t.q, 0.0);
}

TEST(Quality, CentralityScalesWithHowFirmlyTheLinkPresses) {
  HandModel hand;
  Contact c = at(5, 5);
  c.weight = 0.5;
  EXPECT_DOUBLE_EQ(centrality(hand, 0, c), 0.25);
}

TEST(Quality, ParamsValidate) {
  QualityParams qp;
  EXPECT_FALSE(qp.validate().has_value());
  qp.s_p = -1;
  EXPECT_TRUE(qp.validate().has_value());
}

}  // namespace
}  // namespace grasp
