// core/src/shape_match.cpp: the signature is blind to rigid motion and start vertex, the
// alignment recovers any turn (symmetric parts included), a mirror image or another shape does
// not align, and degenerate outlines give no alignment instead of a crash.

#include "grasp/core/shape_match.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "shapes.h"

namespace grasp {
namespace {

using testing::rectangle;

/// An L-shaped part (no symmetry), mm, counter-clockwise.
Polygon l_shape() {
  return {{0, 0}, {60, 0}, {60, 15}, {20, 15}, {20, 40}, {0, 40}};
}

Polygon moved(const Polygon& p, const RigidMotion& m, std::size_t start = 0) {
  Polygon out;
  for (std::size_t k = 0; k < p.size(); ++k) out.push_back(m.apply(p[(k + start) % p.size()]));
  return out;
}

/// Each edge split into n pieces: the same outline with other vertices.
Polygon densified(const Polygon& p, int n) {
  Polygon out;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Vec2 a = p[k], b = p[(k + 1) % p.size()];
    for (int j = 0; j < n; ++j) out.push_back(a + (static_cast<double>(j) / n) * (b - a));
  }
  return out;
}

double turn_error(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

TEST(ShapeSignature, IsBlindToRigidMotionAndStartVertex) {
  const Polygon part = l_shape();
  const ShapeSignature s = shape_signature(part);
  EXPECT_GT(s.area_mm2, 0);
  for (const double turn : {37.0, 90.0, 200.0}) {
    const Polygon other = moved(densified(part, 3), {turn, {120, -45}}, 5);
    EXPECT_LT(signature_distance(s, shape_signature(other)), 0.01) << turn;
  }
  EXPECT_GT(signature_distance(s, shape_signature(rectangle(60, 40))), 0.05);
}

TEST(AlignOutlines, RecoversAnyTurnAndShift) {
  const Polygon part = l_shape();
  for (const double turn : {0.0, 1.0, 37.0, 90.0, 179.0, 200.0, 359.5}) {
    const RigidMotion m{turn, {3.25, -7.5}};
    const auto al = align_outlines(part, moved(densified(part, 2), m, 3));
    ASSERT_TRUE(al.has_value()) << turn;
    EXPECT_LT(turn_error(al->motion.rotation_deg, turn), 0.05) << turn;
    EXPECT_LT(norm(al->motion.translation - m.translation), 0.05) << turn;
    EXPECT_LT(al->rms_mm, 0.02) << turn;
    // A pose moved with it lands where the moved part puts it.
    const HandPose pose{{-40, 10}, 350, {10, 20, 30, 0, 15, 25}};
    const HandPose there = move_pose(pose, al->motion);
    EXPECT_LT(norm(there.palm - m.apply(pose.palm)), 0.1) << turn;
    EXPECT_GE(there.palm_angle_deg, 0);
    EXPECT_LT(there.palm_angle_deg, 360);
    EXPECT_LT(turn_error(there.palm_angle_deg, 350 + turn), 0.05);
    EXPECT_EQ(there.joint_deg, pose.joint_deg);
  }
}

TEST(AlignOutlines, ASymmetricPartAlignsAtOneOfItsTurns) {
  const Polygon square = rectangle(40, 40);
  const auto al = align_outlines(square, moved(square, {63, {1, 2}}));
  ASSERT_TRUE(al.has_value());
  EXPECT_LT(al->rms_mm, 0.02);
  EXPECT_LT(std::fmod(turn_error(al->motion.rotation_deg, 63), 90.0), 0.05);
}

TEST(AlignOutlines, AMirrorImageOrAnotherShapeDoesNotAlign) {
  const Polygon part = l_shape();
  Polygon mirror;
  for (const Vec2& v : part) mirror.push_back({-v.x, v.y});  // clockwise now: either is accepted
  const auto m = align_outlines(part, mirror);
  ASSERT_TRUE(m.has_value());
  EXPECT_GT(m->rms_mm, 1.0) << "a mirrored part is another grasp problem";
  const auto other = align_outlines(part, rectangle(60, 40));
  ASSERT_TRUE(other.has_value());
  EXPECT_GT(other->rms_mm, 1.0);
}

TEST(AlignOutlines, NoiseOfAFractionOfAMillimetreStaysSmall) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.05);
  const Polygon part = densified(l_shape(), 40);
  Polygon seen = moved(part, {123, {5, 5}}, 17);
  for (Vec2& v : seen) v = v + Vec2{noise(rng), noise(rng)};
  const auto al = align_outlines(part, seen);
  ASSERT_TRUE(al.has_value());
  EXPECT_LT(turn_error(al->motion.rotation_deg, 123), 0.3);
  EXPECT_LT(al->rms_mm, 0.1);
}

TEST(AlignOutlines, DegenerateOutlinesGiveNothing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Polygon part = l_shape();
  for (const Polygon& bad : {Polygon{}, Polygon{{0, 0}, {1, 1}}, Polygon{{0, 0}, {1, 1}, {2, 2}},
                             Polygon{{0, 0}, {nan, 1}, {2, 0}}, Polygon{{0, 0}, {0, 0}, {0, 0}}}) {
    EXPECT_FALSE(align_outlines(part, bad).has_value());
    EXPECT_FALSE(align_outlines(bad, part).has_value());
    const ShapeSignature s = shape_signature(bad);
    EXPECT_EQ(s.area_mm2, 0);
    EXPECT_TRUE(std::isinf(signature_distance(s, shape_signature(part))));
    EXPECT_TRUE(std::isinf(signature_distance(shape_signature(part), s)));
  }
}

}  // namespace
}  // namespace grasp
