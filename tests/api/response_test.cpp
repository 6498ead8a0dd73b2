#include "grasp/api/response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include "api_fixtures.h"
#include "grasp/api/request.h"
#include "grasp/api/service.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using testing::coarse_request;
using testing::disc_polygon;
using testing::slug;

constexpr double kPi = std::numbers::pi;

json plan_ok(const json& request, const Executor& exec = serial_executor()) {
  auto r = run_plan(request, exec);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : to_json(r.problem()).dump(2));
  return r.ok() ? *r : json::object();
}

Problem plan_problem(const json& request) {
  auto r = run_plan(request, serial_executor());
  EXPECT_FALSE(r.ok());
  return r.ok() ? Problem{} : r.problem();
}

json without_timing(json j) {
  j.erase("timing_ms");
  return j;
}

void expect_keys(const json& j, std::initializer_list<const char*> keys, const std::string& where) {
  for (const char* k : keys) EXPECT_TRUE(j.contains(k)) << where << " lacks \"" << k << "\"";
}

bool is_point(const json& p) { return p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number(); }

Vec2 point(const json& p) { return {p[0].get<double>(), p[1].get<double>()}; }

/// Q from the RESULT JSON alone: eqs (1)-(8) with links' contacts and lengths, the joints and
/// params.quality.
struct Recomputed {
  std::array<double, 6> w{};
  double xi_index = 0, xi_thumb = 0, q = 0;
};
Recomputed recompute(const json& g, const json& quality) {
  std::array<double, 6> c{}, lc{};
  for (const json& link : g.at("links")) {
    const auto id = link.at("id").get<std::size_t>();
    const json& contact = link.at("contact");
    if (contact.is_null()) continue;
    const double half = link.at("length_mm").get<double>() / 2;
    c[id] = 1.0 - std::min(1.0, contact.at("l_mid_mm").get<double>() / half);
    lc[id] = contact.at("length_mm").get<double>();
  }
  const json& index = g.at("joints_deg").at("index");
  const json& thumb = g.at("joints_deg").at("thumb");
  Recomputed r;
  r.w = {c[0], (c[1] + c[0]) / 2, (c[2] + c[1] + c[0]) / 3, 0, c[4], (c[4] + c[5]) / 2};
  const double s_ind = quality.at("s_ind"), s_th = quality.at("s_th"), s_p = quality.at("s_p");
  r.xi_index = std::tanh(s_ind * (r.w[0] * index[0].get<double>() + r.w[1] * index[1].get<double>() +
                                  r.w[2] * index[2].get<double>()));
  r.xi_thumb = std::tanh(s_th * (r.w[4] * thumb[0].get<double>() + r.w[5] * thumb[1].get<double>()) +
                         s_p * (lc[4] + lc[5]));
  r.q = r.xi_index * r.xi_thumb;
  return r;
}

class PlanResult : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { result_ = new json(plan_ok(coarse_request())); }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  const json& result() const { return *result_; }
  static json* result_;
};
json* PlanResult::result_ = nullptr;

// ------------------------------------------------------------------ RESULT contract

TEST_F(PlanResult, HasEveryContractField) {
  const json& r = result();
  expect_keys(r, {"contour_hash", "object", "best", "alternatives", "curve", "params", "timing_ms"}, "RESULT");
  expect_keys(r["object"], {"vertices", "area_mm2", "centroid", "bbox"}, "object");
  EXPECT_EQ(r["object"]["vertices"], 64);
  // Area of the regular 64-gon; the canonical contour rounds vertices to 1e-6 mm.
  EXPECT_NEAR(r["object"]["area_mm2"].get<double>(), 0.5 * 64 * 30 * 30 * std::sin(2 * kPi / 64), 1e-3);
  EXPECT_TRUE(is_point(r["object"]["centroid"]));
  ASSERT_EQ(r["object"]["bbox"].size(), 4u);
  EXPECT_DOUBLE_EQ(r["object"]["bbox"][0].get<double>(), -30.0);
  EXPECT_DOUBLE_EQ(r["object"]["bbox"][2].get<double>(), 30.0);
  expect_keys(r["params"], {"hand", "quality", "generator", "search", "resolution_mm"}, "params");
  expect_keys(r["timing_ms"], {"total", "sweep"}, "timing_ms");
  EXPECT_GE(r["timing_ms"]["total"].get<double>(), r["timing_ms"]["sweep"].get<double>());
  EXPECT_TRUE(r["alternatives"].is_array());
  EXPECT_LE(r["alternatives"].size(), 3u);
}

TEST_F(PlanResult, EveryGraspHasEveryField) {
  std::vector<json> grasps = {result()["best"]};
  for (const json& g : result()["alternatives"]) grasps.push_back(g);
  for (const json& g : grasps) {
    expect_keys(g, {"approach_deg", "palm", "joints_deg", "q", "xi_index", "xi_thumb", "feasible",
                    "iterations", "links", "converged", "w"},
                "GRASP");
    expect_keys(g["palm"], {"x", "y", "angle_deg"}, "palm");
    EXPECT_EQ(g["palm"]["angle_deg"], g["approach_deg"]);
    EXPECT_EQ(g["joints_deg"]["index"].size(), 3u);
    EXPECT_EQ(g["joints_deg"]["thumb"].size(), 2u);
    EXPECT_EQ(g["w"].size(), 6u);
    EXPECT_TRUE(g["feasible"].is_boolean());
    EXPECT_TRUE(g["converged"].is_boolean());
    EXPECT_TRUE(g["iterations"].is_number_integer());
  }
}

TEST_F(PlanResult, CurveHasOnePointPerApproachAngle) {
  const json& curve = result()["curve"];
  ASSERT_EQ(curve.size(), 36u);
  for (std::size_t k = 0; k < curve.size(); ++k) {
    EXPECT_EQ(curve[k]["approach_deg"].get<double>(), 10.0 * static_cast<double>(k));
    expect_keys(curve[k], {"q", "feasible"}, "curve point");
  }
  // The best grasp is the best feasible point of the curve.
  double best = -1;
  for (const json& c : curve) {
    if (c["feasible"].get<bool>()) best = std::max(best, c["q"].get<double>());
  }
  EXPECT_EQ(result()["best"]["q"].get<double>(), best);
}

TEST_F(PlanResult, LinksAreTheSixStripsInPaperOrder) {
  const json& links = result()["best"]["links"];
  ASSERT_EQ(links.size(), 6u);
  const char* names[] = {"index_distal", "index_middle", "index_proximal", "palm", "thumb_distal", "thumb_proximal"};
  const json& lengths = result()["params"]["hand"]["link_length_mm"];
  const double h = result()["params"]["hand"]["strip_mm"];
  for (std::size_t n = 0; n < 6; ++n) {
    const json& link = links[n];
    EXPECT_EQ(link["id"], n);
    EXPECT_EQ(link["name"], names[n]);
    EXPECT_EQ(link["length_mm"], lengths[names[n]]);
    ASSERT_EQ(link["inner"].size(), 4u);
    ASSERT_EQ(link["outer"].size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_TRUE(is_point(link["inner"][k]));
      EXPECT_TRUE(is_point(link["outer"][k]));
    }
    // Both strips start on the link's axis, run its length and are h deep, on opposite sides.
    const Vec2 base = point(link["inner"][0]), tip = point(link["inner"][1]);
    EXPECT_EQ(point(link["outer"][0]), base);
    EXPECT_NEAR(norm(tip - base), link["length_mm"].get<double>(), 1e-9);
    const Vec2 in = point(link["inner"][3]) - base, out = point(link["outer"][3]) - base;
    EXPECT_NEAR(norm(in), h, 1e-9);
    EXPECT_NEAR(norm(in + out), 0.0, 1e-9);
    const json& contact = link["contact"];
    if (!contact.is_null()) {
      EXPECT_TRUE(is_point(contact["center"]));
      expect_keys(contact, {"l_mid_mm", "length_mm"}, "contact");
      EXPECT_LE(contact["l_mid_mm"].get<double>(), link["length_mm"].get<double>() / 2 + 1e-9);
    }
  }
}

TEST_F(PlanResult, PalmIsTheMidpointOfThePalmsInnerSurfaceFacingItsAngle) {
  const json& g = result()["best"];
  const json& palm_link = g["links"][3];
  const Vec2 mid = 0.5 * (point(palm_link["inner"][2]) + point(palm_link["inner"][3]));
  EXPECT_NEAR(mid.x, g["palm"]["x"].get<double>(), 1e-9);
  EXPECT_NEAR(mid.y, g["palm"]["y"].get<double>(), 1e-9);
  const Vec2 facing = point(palm_link["inner"][3]) - point(palm_link["inner"][0]);
  const double a = g["palm"]["angle_deg"].get<double>() * kPi / 180;
  EXPECT_NEAR(facing.x / norm(facing), std::cos(a), 1e-9);
  EXPECT_NEAR(facing.y / norm(facing), std::sin(a), 1e-9);
}

TEST_F(PlanResult, ParamsCarryTheQualityConstantsAndUnits) {
  const json& q = result()["params"]["quality"];
  const QualityParams defaults;
  EXPECT_EQ(q["s_ind"], defaults.s_ind);
  EXPECT_EQ(q["s_th"], defaults.s_th);
  EXPECT_EQ(q["s_p"], defaults.s_p);
  EXPECT_EQ(q["angle_unit"], "deg");
  EXPECT_EQ(q["contact_length_unit"], "mm");
  EXPECT_EQ(result()["params"]["search"]["step_deg"], 10.0);
  EXPECT_EQ(result()["params"]["resolution_mm"], RasterParams{}.resolution_mm);
}

TEST_F(PlanResult, QRecomputedFromTheJsonAloneMatches) {
  std::vector<json> grasps = {result()["best"]};
  for (const json& g : result()["alternatives"]) grasps.push_back(g);
  ASSERT_GT(result()["best"]["q"].get<double>(), 0.1);  // contacts, so the check is not 0 == 0
  for (const json& g : grasps) {
    const Recomputed r = recompute(g, result()["params"]["quality"]);
    EXPECT_NEAR(r.q, g["q"].get<double>(), 1e-9) << "approach " << g["approach_deg"];
    EXPECT_NEAR(r.xi_index, g["xi_index"].get<double>(), 1e-9);
    EXPECT_NEAR(r.xi_thumb, g["xi_thumb"].get<double>(), 1e-9);
    for (std::size_t n = 0; n < 6; ++n) EXPECT_NEAR(r.w[n], g["w"][n].get<double>(), 1e-12) << n;
  }
}

TEST_F(PlanResult, HashIsSha256Hex) {
  const std::string h = result()["contour_hash"];
  ASSERT_EQ(h.size(), 7u + 64u);
  EXPECT_EQ(h.substr(0, 7), "sha256:");
  EXPECT_EQ(h.find_first_not_of("0123456789abcdef", 7), std::string::npos);
  EXPECT_EQ(result()["algorithm_version"], kAlgorithmVersion);
}

// ------------------------------------------------------------------ determinism

TEST(PlanDeterminism, SameContourAnyOrderAnyThreadsGivesTheSameBytes) {
  const json poly = disc_polygon();
  json reversed_rotated = json::array();
  for (std::size_t k = 0; k < poly.size(); ++k) reversed_rotated.push_back(poly[(40 + poly.size() - k) % poly.size()]);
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

// ------------------------------------------------------------------ contour hash

Polygon disc_mm(int n = 64) {
  Polygon p;
  for (int k = 0; k < n; ++k) p.push_back(30.0 * unit_deg(360.0 * k / n) + Vec2{5, -3});
  return p;
}

TEST(ContourHash, IgnoresOrientationStartVertexAndClosingRepeat) {
  const PlanParams params;
  const Polygon p = disc_mm();
  const std::string h = contour_hash(p, params);
  Polygon reversed(p.rbegin(), p.rend());
  Polygon rotated = p;
  std::rotate(rotated.begin(), rotated.begin() + 17, rotated.end());
  Polygon both = reversed;
  std::rotate(both.begin(), both.begin() + 5, both.end());
  Polygon closed = p;
  closed.push_back(p.front());
  EXPECT_EQ(contour_hash(reversed, params), h);
  EXPECT_EQ(contour_hash(rotated, params), h);
  EXPECT_EQ(contour_hash(both, params), h);
  EXPECT_EQ(contour_hash(closed, params), h);
}

TEST(ContourHash, ChangesWithTheContourAndEveryParameter) {
  const PlanParams params;
  const Polygon p = disc_mm();
  const std::string h = contour_hash(p, params);
  Polygon moved = p;
  for (Vec2& v : moved) v.x += 0.001;
  EXPECT_NE(contour_hash(moved, params), h);
  EXPECT_NE(contour_hash(disc_mm(63), params), h);
  PlanParams q = params;
  q.search.step_deg = 2;
  EXPECT_NE(contour_hash(p, q), h);
  q = params;
  q.quality.s_ind = 0.03;
  EXPECT_NE(contour_hash(p, q), h);
  q = params;
  q.hand.link_length_mm[3] = 81;
  EXPECT_NE(contour_hash(p, q), h);
  q = params;
  q.generator.implementation = Implementation::kLiteral;
  EXPECT_NE(contour_hash(p, q), h);
  q = params;
  q.raster.coverage = Coverage::kBinary;
  EXPECT_NE(contour_hash(p, q), h);
}

TEST(ContourHash, UnitsAreConvertedBeforeHashing) {
  auto mm = parse_plan_request(coarse_request(disc_polygon(60)));
  json cm_request = coarse_request(disc_polygon(6));
  cm_request["units"] = "cm";
  auto cm = parse_plan_request(cm_request);
  ASSERT_TRUE(mm.ok() && cm.ok());
  EXPECT_EQ(contour_hash(mm->polygon, mm->params), contour_hash(cm->polygon, cm->params));
}

TEST(CanonicalContour, IsCounterClockwiseFromTheSmallestVertex) {
  const Polygon cw = {{0, 10}, {10, 10}, {10, 0}, {0, 0}};
  auto c = canonical_contour(cw);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value(), (Polygon{{0, 0}, {10, 0}, {10, 10}, {0, 10}}));
  EXPECT_GT(signed_area(c.value()), 0);
  EXPECT_FALSE(canonical_contour({{0, 0}, {1, 1}, {2, 2}}).ok());  // collinear
}

// ------------------------------------------------------------------ service errors

TEST(RunPlan, TooFewPointsIsADegenerateObject) {
  const json polys[] = {json::array(), json{{0, 0}, {10, 0}}, json{{0, 0}, {10, 0}, {10, 0}, {0, 0}}};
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
  EXPECT_EQ(r.problem().status, 503);
  EXPECT_EQ(slug(r.problem()), "cancelled");
}

TEST(RunPlanText, MalformedBodyIs400) {
  auto r = run_plan_text("{\"object\": ", serial_executor());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.problem().status, 400);
}

// ------------------------------------------------------------------ evaluate

json evaluate_request(json poses) {
  return {{"object", {{"polygon", disc_polygon()}}}, {"poses", std::move(poses)}};
}

TEST(RunEvaluate, ReturnsThePoseUnmovedAndScoresIt) {
  const json pose = {{"palm", {{"x", 0.1}, {"y", -30.3}, {"angle_deg", 90}}},
                     {"joints_deg", {{"index", {10, 60, 70}}, {"thumb", {55, 80}}}}};
  auto r = run_evaluate(evaluate_request({pose}));
  ASSERT_TRUE(r.ok()) << to_json(r.problem()).dump();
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
  ASSERT_TRUE(r.ok()) << to_json(r.problem()).dump();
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
  ASSERT_TRUE(r.ok()) << to_json(r.problem()).dump();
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
