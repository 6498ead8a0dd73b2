#include "grasp/api/frame.h"

#include <gtest/gtest.h>

#include <cmath>

#include "grasp/api/plan_input.h"
#include "grasp/api/service.h"

namespace grasp::api {
namespace {

using nlohmann::json;

constexpr double kTol = 1e-6;
const double kHalf = std::sqrt(0.5);

ApiResult<PlanRequest> with_frame(const json& frame) {
  return parse_plan_request(
      {{"object", {{"polygon", {{0, 0}, {40, 0}, {40, 30}, {0, 30}}}}}, {"frame", frame}});
}

void expect_near(const std::array<double, 3>& got, const std::array<double, 3>& want) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], kTol) << "component " << k;
}

TEST(WorkFrame, XYYawAndHeightByHand) {
  // The plane at (100, 200, 50) mm, turned 90° about the base's z. A palm at (18, 0) mm of the
  // plane facing +x (0°): in the base at (100, 200, 50) + Rz(90°) (18, 0, 0) = (100, 218, 50),
  // facing +y; its y axis (toward the index finger) is the base's -x, its z the base's z; the
  // rotation is 90° about z: q = (0, 0, sin 45°, cos 45°).
  auto r = with_frame({{"x", 100}, {"y", 200}, {"yaw_deg", 90}, {"z", 50}});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_TRUE(r->frame);
  const BasePose p = base_pose(*r->frame, {18, 0}, 0);
  expect_near(p.position_mm, {100, 218, 50});
  expect_near(p.approach, {0, 1, 0});
  const std::array<double, 9> want = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(p.rotation[i], want[i], kTol) << i;
  EXPECT_NEAR(p.quaternion[0], 0, kTol);
  EXPECT_NEAR(p.quaternion[1], 0, kTol);
  EXPECT_NEAR(p.quaternion[2], kHalf, kTol);
  EXPECT_NEAR(p.quaternion[3], kHalf, kTol);
  // Pre-grasp: the square [20, 40] x [-10, 10] is 2 mm ahead of the palm; at a 5 mm start
  // clearance the palm backs off 3 mm along the approach: (100, 215, 50).
  const Polygon square = {{20, -10}, {40, -10}, {40, 10}, {20, 10}};
  EXPECT_NEAR(pre_grasp_backoff_mm(square, {18, 0}, 0, 5), 3, kTol);
  EXPECT_NEAR(pre_grasp_backoff_mm(square, {10, 0}, 0, 5), 0, kTol);  // 10 mm clear already
}

TEST(WorkFrame, AMatrixWithThePlanesZDownByHand) {
  // A 4 x 4 transform: the plane's z points down (a half turn about the base's x), origin at
  // (10, 20, 30). A palm at (1, 2) facing +y of the plane (90°): position (10 + 1, 20 - 2, 30);
  // palm axes x = R (0, 1, 0) = (0, -1, 0), y = R (-1, 0, 0) = (-1, 0, 0), z = (0, 0, -1): a half
  // turn about (1, -1, 0) / √2, q = (√½, -√½, 0, 0).
  auto r = with_frame({{"matrix", {{1, 0, 0, 10}, {0, -1, 0, 20}, {0, 0, -1, 30}, {0, 0, 0, 1}}}});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const BasePose p = base_pose(*r->frame, {1, 2}, 90);
  expect_near(p.position_mm, {11, 18, 30});
  expect_near(p.approach, {0, -1, 0});
  const std::array<double, 9> want = {0, -1, 0, -1, 0, 0, 0, 0, -1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(p.rotation[i], want[i], kTol) << i;
  EXPECT_NEAR(p.quaternion[0], kHalf, kTol);
  EXPECT_NEAR(p.quaternion[1], -kHalf, kTol);
  EXPECT_NEAR(p.quaternion[2], 0, kTol);
  EXPECT_NEAR(p.quaternion[3], 0, kTol);
}

TEST(WorkFrame, QuaternionRotatesLikeItsMatrix) {
  // An arbitrary rotation: q v q* equals R v for the quaternion of R.
  const WorkFrame f =
      *with_frame(
           {{"matrix",
             {{0.36, 0.48, -0.8, 0}, {-0.8, 0.6, 0, 0}, {0.48, 0.64, 0.6, 0}, {0, 0, 0, 1}}}})
           ->frame;
  const BasePose p = base_pose(f, {0, 0}, 37);
  const auto& q = p.quaternion;
  EXPECT_GE(q[3], 0);
  EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1, 1e-12);
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const std::array<double, 9> from_q = {
      1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
      2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
      2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(from_q[i], p.rotation[i], 1e-12) << i;
}

TEST(WorkFrame, BadFramesAreProblemsWithAPointer) {
  auto shape = with_frame({{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}}});
  ASSERT_FALSE(shape.ok());
  EXPECT_EQ(shape.error().status, 400);
  EXPECT_EQ(shape.error().pointer, "/frame/matrix");
  auto scaled = with_frame({{"matrix", {{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 2, 0}, {0, 0, 0, 1}}}});
  ASSERT_FALSE(scaled.ok());
  EXPECT_EQ(scaled.error().status, 422);
  EXPECT_EQ(scaled.error().pointer, "/frame/matrix");
  auto mirror = with_frame({{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, -1, 0}, {0, 0, 0, 1}}}});
  ASSERT_FALSE(mirror.ok());
  EXPECT_NE(mirror.error().detail.find("rotation"), std::string::npos);
  auto row = with_frame({{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}}});
  ASSERT_FALSE(row.ok());
  EXPECT_NE(row.error().detail.find("last row"), std::string::npos);
  auto both = with_frame(
      {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}, {"yaw_deg", 3}});
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error().pointer, "/frame/yaw_deg");
  auto unknown = with_frame({{"roll_deg", 3}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().status, 400);
}

TEST(WorkFrame, APlanAnswerGivesEveryGraspItsBasePoseAndTheSameHash) {
  const json base = {{"object", {{"polygon", {{0, 0}, {60, 0}, {60, 40}, {0, 40}}}}},
                     {"search", {{"step_deg", 30}}},
                     {"alternatives", 1}};
  json framed = base;
  framed["frame"] = {{"x", 400}, {"y", -150}, {"yaw_deg", 30}, {"z", 12}};
  auto plain = prepare_plan(base);
  auto with = prepare_plan(framed);
  ASSERT_TRUE(plain.ok() && with.ok());
  EXPECT_EQ(plain->contour_hash, with->contour_hash) << "a frame answers the same plan";
  auto result = plan_prepared(*with, serial_executor());
  ASSERT_TRUE(result.ok());
  const json out = plan_answer(*result, *with);
  const json without = plan_answer(*result, with->canonical.offset);
  const WorkFrame& f = *with->frame;
  for (const char* key : {"best"}) {
    const json& g = out[key];
    ASSERT_TRUE(g.contains("pose_base"));
    const json& palm = g["palm"];
    const BasePose p =
        base_pose(f, {palm["x"].get<double>(), palm["y"].get<double>()}, palm["angle_deg"]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(g["pose_base"]["position_mm"][k].get<double>(), p.position_mm[k]);
      EXPECT_EQ(g["pose_base"]["approach"][k].get<double>(), p.approach[k]);
    }
    EXPECT_NEAR(g["pose_base"]["position_mm"][2].get<double>(), 12, 1e-12);
    // The pre-grasp pose is behind the palm along the approach, at least the start clearance
    // (the palm touches or wraps the part).
    const double back = g["pose_base"]["pre_grasp"]["backoff_mm"].get<double>();
    EXPECT_GE(back, 5.0);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(g["pose_base"]["pre_grasp"]["position_mm"][k].get<double>(),
                  p.position_mm[k] - back * p.approach[k], 1e-9);
    }
  }
  EXPECT_TRUE(out["alternatives"][0].contains("pose_base"));
  json bare = out;
  bare["best"].erase("pose_base");
  for (json& g : bare["alternatives"]) g.erase("pose_base");
  EXPECT_EQ(bare, without);
}

}  // namespace
}  // namespace grasp::api
