// api/scene.h: the orders, re-planning in the clearing order and what a deadline leaves out, with
// a stand-in part planner (no sweep): its Q of a part grows as the part's obstacles go.
#include "grasp/api/scene.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <thread>

namespace grasp::api {
namespace {

using nlohmann::json;

Polygon square(double x, double y, double side = 30) {
  return {{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}};
}

/// Parts as plan_input makes them: each with every other part as an obstacle.
std::vector<ScenePart> scene_of(const std::vector<Polygon>& outlines) {
  std::vector<ScenePart> parts;
  for (std::size_t k = 0; k < outlines.size(); ++k) {
    std::vector<Polygon> others;
    for (std::size_t j = 0; j < outlines.size(); ++j)
      if (j != k) others.push_back(outlines[j]);
    DecodedImage image;
    image.polygon_mm = outlines[k];
    parts.push_back({parse_plan_request(json::object(), outlines[k], others), image});
  }
  return parts;
}

/// A stand-in planner: best Q = base[k] + 0.2 per near obstacle gone; counts its calls.
struct StandIn {
  std::vector<double> base;
  std::set<std::size_t> cancelled;  ///< parts answered 503
  std::set<std::size_t> faulty;     ///< parts answered 500
  std::map<std::size_t, int> calls;
  std::mutex m;
  ScenePartPlanner planner() {
    return [this](std::size_t k, const PreparedPlan& plan) -> ApiResult<json> {
      {
        const std::lock_guard<std::mutex> lock(m);
        ++calls[k];
      }
      if (cancelled.count(k)) return make_problem(503, "cancelled", "the deadline passed");
      if (faulty.count(k)) return make_problem(500, "internal-error", "internal error");
      const double q = std::max(0.0, base[k] - 0.2 * static_cast<double>(plan.obstacles.size()));
      return json{{"contour_hash", plan.contour_hash},
                  {"obstacles", plan.obstacles.size()},
                  {"best", {{"feasible", true}, {"q", q}}}};
    };
  }
};

// Three squares 10 mm apart in a row and a fourth 2 m away (beyond the hand's reach).
const std::vector<Polygon> kRow = {square(0, 0), square(40, 0), square(80, 0), square(2000, 0)};

TEST(PlanScene, TheQOrderPlansEachPartOnceAndSortsByBestQ) {
  const auto parts = scene_of(kRow);
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok()) << to_json(prepared.error()).dump();
  EXPECT_EQ(prepared->near[0], (std::vector<std::size_t>{1, 2}));
  EXPECT_TRUE(prepared->near[3].empty());
  StandIn stand_in{{0.5, 0.9, 0.6, 0.3}, {}, {}, {}, {}};
  auto out = plan_scene(*prepared, SceneOrder::kQ, serial_executor(), stand_in.planner());
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->objects.size(), 4u);
  for (std::size_t k = 0; k + 1 < 4; ++k) {
    EXPECT_GE(out->objects[k]["best"]["q"].get<double>(),
              out->objects[k + 1]["best"]["q"].get<double>());
    EXPECT_FALSE(out->objects[k].contains("pick"));
  }
  for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(stand_in.calls[k], 1);
  EXPECT_TRUE(out->warnings.empty());
}

TEST(PlanScene, ClearingReplansOnlyTheNeighboursOfEachPick) {
  const auto parts = scene_of(kRow);
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok());
  // With all in place: part 0 Q 0.5, part 1 0.5, part 2 0.6, part 3 (far, no obstacles) 0.3.
  StandIn stand_in{{0.9, 0.9, 1.0, 0.3}, {}, {}, {}, {}};
  auto out = plan_scene(*prepared, SceneOrder::kClearing, serial_executor(), stand_in.planner());
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->objects.size(), 4u);
  std::vector<int> order;
  for (std::size_t k = 0; k < 4; ++k) {
    const json& r = out->objects[k];
    EXPECT_EQ(r["pick"].get<std::size_t>(), k);
    order.push_back(r["part"].get<int>());
  }
  // Part 2 first (0.6); then parts 0 and 1, both near it, re-planned without it (0.7 each, the
  // tie goes to the lower index): part 0; then part 1 without both (0.9); the far part 3 (0.3)
  // last, never re-planned.
  EXPECT_EQ(order, (std::vector<int>{2, 0, 1, 3}));
  EXPECT_EQ(out->objects[0]["assumed_gone"], json::array());
  EXPECT_EQ(out->objects[1]["assumed_gone"], json({0}));
  EXPECT_EQ(out->objects[2]["assumed_gone"], json({0, 1}));
  EXPECT_EQ(out->objects[3]["assumed_gone"], json::array()) << "the far part assumed nothing";
  EXPECT_EQ(out->objects[2]["obstacles"], 0);
  EXPECT_EQ(stand_in.calls[3], 1) << "a pick far from a part does not re-plan it";
  EXPECT_EQ(stand_in.calls[2], 1);
  EXPECT_EQ(stand_in.calls[0], 2);  // all in place, then without part 2
  EXPECT_EQ(stand_in.calls[1], 3);  // and then without part 0
}

TEST(PlanScene, PartsWithNoGraspComeLastUnpickedAndNamed) {
  const auto parts = scene_of(kRow);
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok());
  StandIn stand_in{{0.9, 0.0, 1.0, 0.0}, {}, {}, {}, {}};  // parts 1 and 3 stay at Q 0
  auto out = plan_scene(*prepared, SceneOrder::kClearing, serial_executor(), stand_in.planner());
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->objects.size(), 4u);
  EXPECT_TRUE(out->objects[0].contains("pick"));
  EXPECT_TRUE(out->objects[1].contains("pick"));
  EXPECT_FALSE(out->objects[2].contains("pick"));
  EXPECT_FALSE(out->objects[3].contains("pick"));
  ASSERT_EQ(out->warnings.size(), 1u);
  const std::string w = out->warnings[0].get<std::string>();
  EXPECT_EQ(w.rfind("2 of 4 parts have no grasp", 0), 0u) << w;
  EXPECT_NE(w.find("part 1 at (55.0, 15.0) mm"), std::string::npos) << w;
  EXPECT_NE(w.find("part 3 at (2015.0, 15.0) mm"), std::string::npos) << w;
}

TEST(PlanScene, ADeadlineAnswersThePartsPlannedAndNamesTheOthers) {
  const auto parts = scene_of(kRow);
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok());
  for (SceneOrder order : {SceneOrder::kQ, SceneOrder::kClearing}) {
    StandIn stand_in{{0.9, 0.9, 1.0, 0.3}, {1, 3}, {}, {}, {}};
    auto out = plan_scene(*prepared, order, serial_executor(), stand_in.planner());
    ASSERT_TRUE(out.ok()) << scene_order_name(order);
    ASSERT_EQ(out->objects.size(), 2u);
    ASSERT_EQ(out->warnings.size(), 1u);
    const std::string w = out->warnings[0].get<std::string>();
    EXPECT_EQ(w.rfind("2 of 4 parts were not planned, part 1 at (55.0, 15.0) mm, part 3 at", 0), 0u)
        << w;
    EXPECT_NE(w.find("the deadline passed"), std::string::npos) << w;
    // Once stopped nothing is re-planned: each part was asked once.
    for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(stand_in.calls[k], 1) << k;
  }
  StandIn none{{0.9, 0.9, 1.0, 0.3}, {0, 1, 2, 3}, {}, {}, {}};
  auto out = plan_scene(*prepared, SceneOrder::kQ, serial_executor(), none.planner());
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.error().status, 503);
  // A fault is not a part left out: it is the scene's answer, whatever else was planned.
  StandIn fault{{0.9, 0.9, 1.0, 0.3}, {}, {2}, {}, {}};
  auto failed = plan_scene(*prepared, SceneOrder::kClearing, serial_executor(), fault.planner());
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.error().status, 500);
}

TEST(PlanScene, ThreadsGiveTheSameAnswer) {
  const auto parts = scene_of(kRow);
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok());
  const Executor two = [](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < 2; ++t)
      pool.emplace_back([&] {
        for (std::size_t k = next++; k < n; k = next++) body(k);
      });
    for (std::thread& t : pool) t.join();
  };
  StandIn a{{0.9, 0.9, 1.0, 0.3}, {}, {}, {}, {}}, b{{0.9, 0.9, 1.0, 0.3}, {}, {}, {}, {}};
  auto serial = plan_scene(*prepared, SceneOrder::kClearing, serial_executor(), a.planner());
  auto threaded = plan_scene(*prepared, SceneOrder::kClearing, two, b.planner());
  ASSERT_TRUE(serial.ok() && threaded.ok());
  EXPECT_EQ(json(serial->objects), json(threaded->objects));
}

TEST(PrepareScene, TheLargestPartOrABadFieldIsTheScenesProblem) {
  auto parts = scene_of(kRow);
  parts[2].request = make_problem(422, "invalid-argument", "too small", "/object/polygon");
  auto prepared = prepare_scene(parts);
  ASSERT_TRUE(prepared.ok());
  EXPECT_FALSE(prepared->plans[2].has_value());
  ASSERT_EQ(prepared->warnings.size(), 1u);
  EXPECT_EQ(prepared->warnings[0], "part 2 (by area, largest 0) was not planned: too small");
  parts[0].request = make_problem(422, "invalid-argument", "too small", "/object/polygon");
  EXPECT_FALSE(prepare_scene(parts).ok());
  parts = scene_of(kRow);
  parts[1].request = make_problem(400, "invalid-request", "unknown field");
  EXPECT_EQ(prepare_scene(parts).error().status, 400);
}

}  // namespace
}  // namespace grasp::api
