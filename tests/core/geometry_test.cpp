#include "grasp/core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace grasp {
namespace {

TEST(Geometry, UnitDegIsExactUnderQuarterTurns) {
  for (int a = -720; a <= 720; a += 7) {
    const Vec2 u = unit_deg(a);
    EXPECT_EQ(unit_deg(a + 90), rot90(u)) << a;
    EXPECT_EQ(unit_deg(a + 180), -u) << a;
    EXPECT_NEAR(u.x, std::cos(a * M_PI / 180), 1e-13);
    EXPECT_NEAR(u.y, std::sin(a * M_PI / 180), 1e-13);
  }
  EXPECT_EQ(unit_deg(90), (Vec2{0, 1}));
}

TEST(Geometry, AreaAndCentroidOfAnOffsetSquare) {
  const Polygon sq = {{10, 20}, {14, 20}, {14, 24}, {10, 24}};
  EXPECT_DOUBLE_EQ(signed_area(sq), 16.0);
  const Polygon cw(sq.rbegin(), sq.rend());
  EXPECT_DOUBLE_EQ(signed_area(cw), -16.0);
  const Vec2 c = area_centroid(cw);
  EXPECT_NEAR(c.x, 12.0, 1e-12);
  EXPECT_NEAR(c.y, 22.0, 1e-12);
  EXPECT_DOUBLE_EQ(max_radius(sq, c), std::sqrt(8.0));
}

TEST(Geometry, CleanPolygonDropsRepeatsAndClosingVertex) {
  const Polygon p = {{0, 0}, {0, 0}, {5, 0}, {5, 5}, {0, 5}, {0, 0}};
  auto r = clean_polygon(p);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->size(), 4u);
}

TEST(Geometry, CleanPolygonRefusesBadInputWithAMessage) {
  auto few = clean_polygon({{0, 0}, {1, 1}, {1, 1}});
  ASSERT_FALSE(few.ok());
  EXPECT_EQ(few.error().code, ErrorCode::kDegenerateObject);
  EXPECT_NE(few.error().message.find("3 distinct"), std::string::npos);

  auto flat = clean_polygon({{0, 0}, {1, 1}, {2, 2}, {3, 3}});
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.error().message.find("zero area"), std::string::npos);

  auto nan = clean_polygon({{0, 0}, {1, NAN}, {2, 0}});
  ASSERT_FALSE(nan.ok());
  EXPECT_EQ(nan.error().code, ErrorCode::kInvalidArgument);
  EXPECT_NE(nan.error().message.find("vertex 1"), std::string::npos);

  auto huge = clean_polygon({{0, 0}, {1e308, 0}, {0, 1}});
  ASSERT_FALSE(huge.ok());
  EXPECT_EQ(huge.error().code, ErrorCode::kInvalidArgument);

  EXPECT_FALSE(clean_polygon({}).ok());
}

}  // namespace
}  // namespace grasp
