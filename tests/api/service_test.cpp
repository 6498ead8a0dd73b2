#include "grasp/api/service.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <thread>

#include "api_fixtures.h"
#include "grasp/api/response.h"
#include "plan_checks.h"

// api/src/service.cpp: run_plan, run_evaluate, run_quality, prepare_plan and defaults_json.

namespace grasp::api {
namespace {

using nlohmann::json;
using namespace testing;  // api_fixtures.h, plan_checks.h

// ------------------------------------------------------------------ determinism

TEST(PlanDeterminism, SameContourAnyOrderAnyThreadsGivesTheSameBytes) {
  const json poly = disc_polygon();
  json reversed_rotated = json::array();
  for (std::size_t k = 0; k < poly.size(); ++k)
    reversed_rotated.push_back(poly[(40 + poly.size() - k) % poly.size()]);
  const Executor two_threads = [](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t k; (k = next.fetch_add(1)) < n;) body(k);
    };
    std::thread t(work);
    work();
    t.join();
  };
  const json a = without_timing(plan_ok(coarse_request(poly)));
  const json b = without_timing(plan_ok(coarse_request(reversed_rotated), two_threads));
  EXPECT_EQ(a["contour_hash"], b["contour_hash"]);
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(Translation, EvaluateAnswersInTheCallersFrame) {
  // The same disc at two places, the same pose relative to it: the same score, poses as sent.
  const Vec2 t{-500, 42};
  json moved = json::array();
  for (const json& v : disc_polygon())
    moved.push_back({v[0].get<double>() + t.x, v[1].get<double>() + t.y});
  const json pose = {{"palm", {{"x", 0.1}, {"y", -30.3}, {"angle_deg", 90}}},
                     {"joints_deg", {{"index", {10, 60, 70}}, {"thumb", {55, 80}}}}};
  json moved_pose = pose;
  moved_pose["palm"]["x"] = 0.1 + t.x;
  moved_pose["palm"]["y"] = -30.3 + t.y;
  auto a = run_evaluate({{"object", {{"polygon", disc_polygon()}}}, {"poses", {pose}}});
  auto b = run_evaluate({{"object", {{"polygon", moved}}}, {"poses", {moved_pose}}});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ((*b)["grasps"][0]["palm"], moved_pose["palm"]);
  EXPECT_NEAR((*b)["grasps"][0]["q"].get<double>(), (*a)["grasps"][0]["q"].get<double>(), 1e-9);
  EXPECT_EQ((*a)["contour_hash"], (*b)["contour_hash"]);
}

// ------------------------------------------------------------------ service errors

TEST(RunPlan, TooFewPointsIsADegenerateObject) {
  const json polys[] = {json::array(), json{{0, 0}, {10, 0}},
                        json{{0, 0}, {10, 0}, {10, 0}, {0, 0}}};
  for (const json& poly : polys) {
    const Problem p = plan_problem(coarse_request(poly));
    EXPECT_EQ(p.status, 422) << poly.dump();
    EXPECT_EQ(slug(p), "degenerate-object") << poly.dump();
    EXPECT_EQ(p.pointer, "/object/polygon");
  }
}

TEST(RunPlan, HugeCoordinatesAreRejectedByTheCore) {
  const Problem p = plan_problem(coarse_request(json{{0, 0}, {1e308, 0}, {0, 10}}));
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/object/polygon");
  json request = coarse_request(json{{0, 0}, {1e306, 0}, {0, 10}});
  request["units"] = "in";  // 1e306 in overflows to inf mm
  EXPECT_EQ(plan_problem(request).status, 422);
}

TEST(RunPlan, ObjectSizeLimits) {
  EXPECT_EQ(slug(plan_problem(coarse_request(disc_polygon(400)))), "object-too-large");
  EXPECT_EQ(slug(plan_problem(coarse_request(disc_polygon(1)))), "object-too-small");
}

TEST(RunPlan, StopPredicateCancelsWith503) {
  auto r = run_plan(coarse_request(), serial_executor(), [] { return true; });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 503);
  EXPECT_EQ(slug(r.error()), "cancelled");
}

TEST(RunPlanText, MalformedBodyIs400) {
  auto r = run_plan_text("{\"object\": ", serial_executor());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
}

// ------------------------------------------------------------------ evaluate

json evaluate_request(json poses) {
  return {{"object", {{"polygon", disc_polygon()}}}, {"poses", std::move(poses)}};
}

TEST(RunEvaluate, ReturnsThePoseUnmovedAndScoresIt) {
  const json pose = {{"palm", {{"x", 0.1}, {"y", -30.3}, {"angle_deg", 90}}},
                     {"joints_deg", {{"index", {10, 60, 70}}, {"thumb", {55, 80}}}}};
  auto r = run_evaluate(evaluate_request({pose}));
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  ASSERT_EQ((*r)["grasps"].size(), 1u);
  const json& g = (*r)["grasps"][0];
  EXPECT_EQ(g["palm"], pose["palm"]);
  EXPECT_EQ(g["joints_deg"], pose["joints_deg"]);
  EXPECT_EQ(g["approach_deg"], 90);
  EXPECT_EQ(g["iterations"], 0);
  const Recomputed q = recompute(g, (*r)["params"]["quality"]);
  EXPECT_NEAR(q.q, g["q"].get<double>(), 1e-9);
  expect_keys(*r, {"contour_hash", "object", "params", "timing_ms"}, "evaluate response");
}

TEST(RunEvaluate, ContactIsNullWhereNothingTouches) {
  // Open flat hand 10 mm below a 60 mm disc, facing it: nothing touches.
  const json pose = {{"palm", {{"x", 0}, {"y", -40}, {"angle_deg", 90}}},
                     {"joints_deg", {{"index", {0, 0, 0}}, {"thumb", {0, 0}}}}};
  auto r = run_evaluate(evaluate_request({pose}));
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  const json& g = (*r)["grasps"][0];
  for (const json& link : g["links"]) EXPECT_TRUE(link["contact"].is_null()) << link["name"];
  EXPECT_EQ(g["q"], 0.0);
  EXPECT_TRUE(g["feasible"].get<bool>());
}

TEST(RunEvaluate, PlannedBestPoseScoresTheSame) {
  const json plan = plan_ok(coarse_request());
  const json& best = plan["best"];
  const json pose = {{"palm", best["palm"]}, {"joints_deg", best["joints_deg"]}};
  auto r = run_evaluate(evaluate_request({pose}));
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  const json& g = (*r)["grasps"][0];
  EXPECT_NEAR(g["q"].get<double>(), best["q"].get<double>(), 1e-9);
  EXPECT_EQ(g["feasible"], best["feasible"]);
  for (std::size_t n = 0; n < 6; ++n) {
    EXPECT_EQ(g["links"][n]["contact"].is_null(), best["links"][n]["contact"].is_null()) << n;
  }
}

TEST(Defaults, ListEveryConstantAndLimit) {
  const json d = defaults_json();
  EXPECT_EQ(d["hand"], hand_json(HandModel{}));
  EXPECT_EQ(d["hand"]["link_length_mm"].size(), 6u);
  EXPECT_EQ(d["hand"]["joint_limits_deg"].size(), 5u);
  EXPECT_EQ(d["hand"]["max_object_extent_mm"], HandModel{}.max_object_extent_mm());
  EXPECT_EQ(d["generator"]["max_iterations"], GeneratorParams{}.max_iterations);
  EXPECT_EQ(d["search"]["to_deg"], SearchParams{}.to_deg);
  EXPECT_EQ(d["limits"]["max_vertices"], RequestLimits{}.max_vertices);
  EXPECT_EQ(d["raster"]["supersample"], RasterParams{}.supersample);
}

}  // namespace
}  // namespace grasp::api

namespace grasp::api {
namespace {

TEST(RunQuality, MustShowValuesAndDegenerateInputs) {
  const json four = {{"contacts",
                      {{{"point", {1, 0.5}}, {"normal", {-1, 0}}},
                       {{"point", {-1, -0.5}}, {"normal", {1, 0}}},
                       {{"point", {0.5, 1}}, {"normal", {0, -1}}},
                       {{"point", {-0.5, -1}}, {"normal", {0, 1}}}}},
                     {"mu", 0.5}};
  auto r = run_quality(four);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE((*r)["form_closure"].get<bool>());
  EXPECT_NEAR((*r)["epsilon_frictionless"].get<double>(), 0.35355, 1e-4);
  EXPECT_EQ((*r)["contacts"][0]["link"], -1);
  const json pinch = {
      {"contacts",
       {{{"point", {1, 0}}, {"normal", {-2, 0}}}, {{"point", {-1, 0}}, {"normal", {1, 0}}}}}};
  r = run_quality(pinch);
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR((*r)["epsilon"].get<double>(), 1.0 / 3, 1e-4);
  EXPECT_FALSE((*r)["form_closure"].get<bool>());
  auto bad = run_quality_text(R"({"contacts": [{"point": [0, 0], "normal": [1, 0]}]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().status, 422);
  bad = run_quality_text(
      R"({"contacts": [{"point": [0, 0], "normal": [0, 0]}, {"point": [1, 0], "normal": [1, 0]}]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().status, 422);
  bad = run_quality_text(
      R"({"contacts": [{"point": [0, "x"], "normal": [0, 1]}, {"point": [1, 0], "normal": [1, 0]}]})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().status, 400);
}

}  // namespace
}  // namespace grasp::api

// ------------------------------------------------------------------ obstacles

namespace grasp::api {
namespace {

json wall_request(double gap_mm, Vec2 shift = {0, 0}) {
  json r = testing::coarse_request({{shift.x - 30, shift.y - 20},
                                    {shift.x + 30, shift.y - 20},
                                    {shift.x + 30, shift.y + 20},
                                    {shift.x - 30, shift.y + 20}});
  const double y = shift.y + 20 + gap_mm;
  r["obstacles"] = {
      {{shift.x - 150, y}, {shift.x + 150, y}, {shift.x + 150, y + 10}, {shift.x - 150, y + 10}}};
  return r;
}

TEST(Obstacles, NearObstaclesAreInTheHashAndTheResultFarOnesAreNot) {
  json free = wall_request(0);
  free.erase("obstacles");
  const auto plain = prepare_plan(free);
  const auto near = prepare_plan(wall_request(25));
  const auto far = prepare_plan(wall_request(400));
  ASSERT_TRUE(plain.ok() && near.ok() && far.ok());
  EXPECT_NE(near->contour_hash, plain->contour_hash);
  EXPECT_EQ(far->contour_hash, plain->contour_hash) << "no obstacle near: the same problem";
  EXPECT_EQ(near->obstacles.size(), 1u);
  EXPECT_TRUE(far->obstacles.empty());
  // The same scene moved: the same hash.
  const auto moved = prepare_plan(wall_request(25, {1000.5, -20.25}));
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(moved->contour_hash, near->contour_hash);
  const auto out = run_plan(wall_request(25, {1000.5, -20.25}), serial_executor());
  ASSERT_TRUE(out.ok());
  ASSERT_TRUE(out->contains("obstacles"));
  EXPECT_NEAR((*out)["obstacles"][0][0][0].get<double>(), 1000.5 - 150, 1e-6);
  const auto plain_out = run_plan(free, serial_executor());
  EXPECT_FALSE(plain_out->contains("obstacles"));
}

TEST(Obstacles, NoRoomSaysSoInTheWarnings) {
  json r = testing::coarse_request({{-30, -20}, {30, -20}, {30, 20}, {-30, 20}});
  // A block covering all but the part's own pocket (a U of 300 mm walls, 1 mm off the part).
  r["obstacles"] = {{{-331, 21}, {331, 21}, {331, 321}, {-331, 321}},
                    {{-331, -321}, {331, -321}, {331, -21}, {-331, -21}},
                    {{31, -21}, {331, -21}, {331, 21}, {31, 21}},
                    {{-331, -21}, {-31, -21}, {-31, 21}, {-331, 21}}};
  const auto out = run_plan(r, serial_executor());
  ASSERT_TRUE(out.ok());
  EXPECT_FALSE((*out)["best"]["feasible"].get<bool>());
  ASSERT_FALSE((*out)["warnings"].empty());
  EXPECT_NE((*out)["warnings"][0].get<std::string>().find("no feasible grasp"), std::string::npos);
  // The free-space search looked too, and the warning says how hard: every sampled pose and how
  // many of them were clear enough to run (none: 1 mm leaves no room).
  ASSERT_EQ((*out)["warnings"].size(), 2u);
  const std::string none = (*out)["warnings"][1].get<std::string>();
  EXPECT_EQ(none.rfind("no enveloping grasp", 0), 0u) << none;
  EXPECT_NE(none.find("a search of " + std::to_string(FreeSpaceParams{}.samples) +
                      " palm poses sampled around it (0 of them clear"),
            std::string::npos)
      << none;
}

}  // namespace
}  // namespace grasp::api
