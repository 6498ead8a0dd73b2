#include "grasp/api/request.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "api_fixtures.h"
#include "grasp/api/response.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using testing::coarse_request;
using testing::disc_polygon;
using testing::slug;

Problem plan_problem(const json& request, const RequestLimits& limits = {}) {
  auto r = parse_plan_request(request, limits);
  EXPECT_FALSE(r.ok()) << "request was accepted: " << request.dump();
  return r.ok() ? Problem{} : r.error();
}

bool mentions(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

// ------------------------------------------------------------------ valid requests

TEST(ParsePlanRequest, ReadsEveryDocumentedField) {
  const json request = {
      {"object", {{"polygon", {{0, 0}, {50, 0}, {50, 30}, {0, 30}}}}},
      {"units", "mm"},
      {"hand",
       {{"link_length_mm", {{"palm", 90}, {"thumb_distal", 32}}},
        {"strip_mm", 2.5},
        {"joint_limits_deg", {{"index_middle", {5, 80}}, {"thumb_proximal", {0, 70}}}}}},
      {"quality", {{"s_ind", 0.03}, {"s_th", 0.04}, {"s_p", 0.01}}},
      {"resolution_mm", 0.75},
      {"coverage", "binary"},
      {"generator",
       {{"implementation", "literal"},
        {"alpha", 0.5},
        {"max_iterations", 400},
        {"stop_threshold", 0.05}}},
      {"search",
       {{"from_deg", 10}, {"to_deg", 100}, {"step_deg", 5}, {"alternative_separation_deg", 30}}},
      {"alternatives", 5}};
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  const PlanParams& p = r->params;
  ASSERT_EQ(r->polygon.size(), 4u);
  EXPECT_EQ(r->polygon[2], (Vec2{50, 30}));
  EXPECT_EQ(p.hand.link_length_mm[3], 90);
  EXPECT_EQ(p.hand.link_length_mm[4], 32);
  EXPECT_EQ(p.hand.link_length_mm[0], HandModel{}.link_length_mm[0]);  // untouched
  EXPECT_EQ(p.hand.strip_mm, 2.5);
  EXPECT_EQ(p.hand.joint_min_deg[1], 5);
  EXPECT_EQ(p.hand.joint_max_deg[1], 80);
  EXPECT_EQ(p.hand.joint_max_deg[5], 70);
  EXPECT_EQ(p.quality.s_ind, 0.03);
  EXPECT_EQ(p.quality.s_th, 0.04);
  EXPECT_EQ(p.quality.s_p, 0.01);
  EXPECT_EQ(p.raster.resolution_mm, 0.75);
  EXPECT_EQ(p.raster.coverage, Coverage::kBinary);
  EXPECT_EQ(p.generator.implementation, Implementation::kLiteral);
  EXPECT_EQ(p.generator.alpha, 0.5);
  EXPECT_EQ(p.generator.max_iterations, 400);
  EXPECT_EQ(p.generator.stop_threshold, 0.05);
  EXPECT_EQ(p.search.from_deg, 10);
  EXPECT_EQ(p.search.to_deg, 100);
  EXPECT_EQ(p.search.step_deg, 5);
  EXPECT_EQ(p.search.alternative_separation_deg, 30);
  EXPECT_EQ(p.search.alternatives, 5);
}

TEST(ParsePlanRequest, OnlyTheObjectGivesTheDefaults) {
  auto r = parse_plan_request({{"object", {{"polygon", disc_polygon()}}}});
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  EXPECT_EQ(params_json(r->params), params_json(PlanParams{}));
  EXPECT_EQ(r->polygon.size(), 64u);
}

TEST(ParsePlanRequest, ResolutionAndCoverageMayComeInRaster) {
  auto r = parse_plan_request(
      {{"object", {{"polygon", disc_polygon()}}},
       {"raster", {{"resolution_mm", 1.0}, {"coverage", "binary"}, {"supersample", 4}}}});
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  EXPECT_EQ(r->params.raster.resolution_mm, 1.0);
  EXPECT_EQ(r->params.raster.coverage, Coverage::kBinary);
  EXPECT_EQ(r->params.raster.supersample, 4);
}

TEST(ParsePlanRequest, ParamsOfAResultCanBeSentBack) {
  PlanParams p;
  p.hand.link_length_mm[3] = 85;
  p.quality.s_p = 0.02;
  p.raster.resolution_mm = 1.0;
  p.generator.beta = 12;
  p.search.step_deg = 15;
  p.search.alternatives = 2;
  json request = params_json(p);  // hand with its derived extents, quality with its units, ...
  request["object"] = {{"polygon", disc_polygon()}};
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  EXPECT_EQ(params_json(r->params), params_json(p));
}

// ------------------------------------------------------------------ units

TEST(ParsePlanRequest, UnitsScaleThePolygonToMillimetres) {
  const json poly = {{1.5, -2}, {4, 0}, {0, 3}};
  const std::pair<const char*, double> units[] = {{"mm", 1}, {"cm", 10}, {"m", 1000}, {"in", 25.4}};
  for (const auto& [name, factor] : units) {
    auto r = parse_plan_request({{"object", {{"polygon", poly}}}, {"units", name}});
    ASSERT_TRUE(r.ok()) << name << ": " << to_json(r.error()).dump();
    ASSERT_EQ(r->polygon.size(), 3u);
    EXPECT_DOUBLE_EQ(r->polygon[0].x, 1.5 * factor) << name;
    EXPECT_DOUBLE_EQ(r->polygon[0].y, -2 * factor) << name;
    EXPECT_DOUBLE_EQ(r->polygon[2].y, 3 * factor) << name;
  }
}

TEST(ParsePlanRequest, UnitsDoNotScaleTheHand) {
  auto r = parse_plan_request(
      {{"object", {{"polygon", disc_polygon(6.0)}}}, {"units", "cm"}, {"hand", {{"strip_mm", 4}}}});
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  EXPECT_EQ(r->params.hand.strip_mm, 4);
  EXPECT_NEAR(r->polygon[0].x, 30.0, 1e-12);
}

TEST(ParsePlanRequest, UnknownUnitsAreRejectedWithTheChoices) {
  const Problem p = plan_problem({{"object", {{"polygon", disc_polygon()}}}, {"units", "ft"}});
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/units");
  EXPECT_TRUE(mentions(p.detail, "mm, cm, m, in")) << p.detail;
}

// ------------------------------------------------------------------ unknown fields

TEST(ParsePlanRequest, UnknownTopLevelFieldIsNamedWithTheAllowedOnes) {
  json request = coarse_request();
  request["serch"] = {{"step_deg", 5}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(slug(p), "invalid-request");
  EXPECT_EQ(p.pointer, "/serch");
  EXPECT_TRUE(mentions(p.detail, "\"serch\"")) << p.detail;
  EXPECT_TRUE(mentions(p.detail, "did you mean \"search\"")) << p.detail;
  EXPECT_TRUE(mentions(p.detail, "allowed fields: object, units, hand")) << p.detail;
}

TEST(ParsePlanRequest, UnknownNestedFieldsAreRejectedToo) {
  json request = coarse_request();
  request["hand"] = {{"link_length_mm", {{"pinky", 10}}}};
  request["search"]["stepdeg"] = 2;
  request["generator"] = {{"alpah", 0.3}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  ASSERT_EQ(p.errors.size(), 3u) << to_json(p).dump();
  std::vector<std::string> pointers;
  for (const FieldError& e : p.errors) pointers.push_back(e.pointer);
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/hand/link_length_mm/pinky"),
            pointers.end());
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/search/stepdeg"), pointers.end());
  EXPECT_NE(std::find(pointers.begin(), pointers.end(), "/generator/alpah"), pointers.end());
}

TEST(ParsePlanRequest, PointerEscapesSlashAndTilde) {
  json request = coarse_request();
  request["a/b~c"] = 1;
  EXPECT_EQ(plan_problem(request).pointer, "/a~1b~0c");
}

TEST(ParsePlanRequest, EvaluateFieldsAreUnknownToPlan) {
  json request = coarse_request();
  request["poses"] = json::array();
  EXPECT_EQ(plan_problem(request).pointer, "/poses");
}

// ------------------------------------------------------------------ wrong types and shapes

TEST(ParsePlanRequest, WrongTypeIsRejectedWithItsPointer) {
  json request = coarse_request();
  request["search"]["step_deg"] = "1";
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search/step_deg");
  EXPECT_TRUE(mentions(p.detail, "must be a number")) << p.detail;
  EXPECT_TRUE(mentions(p.detail, "string")) << p.detail;
}

TEST(ParsePlanRequest, RobustRankingOptionsAreReadValidatedAndHashed) {
  json request = coarse_request();
  request["search"]["rank"] = "q";
  request["search"]["robust_window_deg"] = 6;
  request["search"]["robust_offset_mm"] = 0.25;
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->params.search.rank, Rank::kQ);
  EXPECT_EQ(r->params.search.robust_window_deg, 6);
  EXPECT_EQ(r->params.search.robust_offset_mm, 0.25);
  auto plain = parse_plan_request(coarse_request());
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->params.search.rank, Rank::kQRobust);
  EXPECT_NE(contour_hash(r->polygon, r->params), contour_hash(plain->polygon, plain->params));

  json wrong = coarse_request();
  wrong["search"]["rank"] = "robust";
  Problem p = plan_problem(wrong);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search/rank");
  EXPECT_TRUE(mentions(p.detail, "q_robust")) << p.detail;

  json far = coarse_request();
  far["search"]["robust_offset_mm"] = 9;
  p = plan_problem(far);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/search/robust_offset_mm");
  EXPECT_TRUE(mentions(p.detail, "within [0, 5] mm")) << p.detail;
}

TEST(ParsePlanRequest, SearchModeIsReadEchoedAndHashed) {
  json request = coarse_request();
  request["search"]["mode"] = "exhaustive";
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->params.search.mode, SearchMode::kExhaustive);
  EXPECT_EQ(params_json(r->params)["search"]["mode"], "exhaustive");
  auto plain = parse_plan_request(coarse_request());
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->params.search.mode, SearchMode::kFast);
  EXPECT_EQ(params_json(plain->params)["search"]["mode"], "fast");
  EXPECT_NE(contour_hash(r->polygon, r->params), contour_hash(plain->polygon, plain->params));

  json wrong = coarse_request();
  wrong["search"]["mode"] = "quick";
  const Problem p = plan_problem(wrong);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search/mode");
  EXPECT_TRUE(mentions(p.detail, "exhaustive")) << p.detail;
}

TEST(ParsePlanRequest, WarmStartOptionsAreReadValidatedAndHashed) {
  json request = coarse_request();
  request["search"]["warm_start"] = true;
  request["search"]["warm_chunk"] = 30;
  request["search"]["warm_gain_floor"] = 0.5;
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->params.search.warm_start);
  EXPECT_EQ(r->params.search.warm_chunk, 30);
  EXPECT_EQ(r->params.search.warm_gain_floor, 0.5);
  auto cold = parse_plan_request(coarse_request());
  ASSERT_TRUE(cold.ok());
  EXPECT_FALSE(cold->params.search.warm_start);
  EXPECT_NE(contour_hash(r->polygon, r->params), contour_hash(cold->polygon, cold->params));

  json wrong = coarse_request();
  wrong["search"]["warm_start"] = 1;
  Problem p = plan_problem(wrong);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search/warm_start");
  EXPECT_TRUE(mentions(p.detail, "true or false")) << p.detail;

  json zero = coarse_request();
  zero["search"]["warm_chunk"] = 0;
  p = plan_problem(zero);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/search/warm_chunk");
}

// Found by fuzz_request: the parser quotes the bytes it stopped at; invalid UTF-8 there made the
// problem unserialisable by a strict dump().
TEST(ParseJsonText, InvalidUtf8InTheBodyGivesAProblemThatSerialises) {
  const std::string body = "{\"object\": \xff\xfe\x80}";
  auto r = parse_json_text(body);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
  EXPECT_NO_THROW((void)to_json(r.error()).dump());
}

TEST(ParsePlanRequest, BooleanIsNotANumber) {
  json request = coarse_request();
  request["hand"] = {{"strip_mm", true}};
  EXPECT_EQ(plan_problem(request).pointer, "/hand/strip_mm");
}

TEST(ParsePlanRequest, IntegerFieldsRejectFractions) {
  json request = coarse_request();
  request["generator"] = {{"max_iterations", 2.5}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/generator/max_iterations");
  EXPECT_TRUE(mentions(p.detail, "integer")) << p.detail;
}

TEST(ParsePlanRequest, IntegralFloatIsAnInteger) {
  json request = coarse_request();
  request["alternatives"] = 2.0;
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  EXPECT_EQ(r->params.search.alternatives, 2);
}

TEST(ParsePlanRequest, SectionThatIsNotAnObject) {
  json request = coarse_request();
  request["search"] = json::array({0, 359, 1});
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search");
  EXPECT_TRUE(mentions(p.detail, "must be an object")) << p.detail;
}

TEST(ParsePlanRequest, BodyThatIsNotAnObject) {
  const Problem p = plan_problem(json::array({1, 2}));
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "");
}

TEST(ParsePlanRequest, MissingObject) {
  const Problem p = plan_problem({{"search", {{"step_deg", 10}}}});
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/object");
  EXPECT_TRUE(mentions(p.detail, "missing required field")) << p.detail;
}

TEST(ParsePlanRequest, MissingPolygon) {
  const Problem p = plan_problem({{"object", json::object()}});
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/object/polygon");
}

TEST(ParsePlanRequest, PolygonPointsMustBePairsOfNumbers) {
  const json bad_points[] = {json{1, 2, 3}, json{1}, json{"a", 1}, json(5), json{{1, 2}}};
  for (const json& point : bad_points) {
    const json request = {{"object", {{"polygon", {{0, 0}, {10, 0}, point, {0, 10}}}}}};
    const Problem p = plan_problem(request);
    EXPECT_EQ(p.status, 400) << point.dump();
    EXPECT_TRUE(p.pointer == "/object/polygon/2" || p.pointer == "/object/polygon/2/0")
        << p.pointer;
  }
}

TEST(ParsePlanRequest, PolygonMustBeAnArray) {
  const Problem p = plan_problem({{"object", {{"polygon", {{"x", 1}}}}}});
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/object/polygon");
}

TEST(ParsePlanRequest, CollectsEveryShapeError) {
  json request = coarse_request();
  request["search"]["step_deg"] = "1";
  request["quality"] = {{"s_ind", nullptr}};
  request["units"] = 3;
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.errors.size(), 3u) << to_json(p).dump();
  EXPECT_TRUE(mentions(p.detail, "and 2 more errors")) << p.detail;
}

TEST(ParsePlanRequest, ErrorListIsCapped) {
  json poly = json::array();
  for (int k = 0; k < 100; ++k) poly.push_back("bad");
  const Problem p = plan_problem({{"object", {{"polygon", poly}}}});
  EXPECT_LE(p.errors.size(), 20u);
  EXPECT_TRUE(mentions(p.detail, "and 99 more errors")) << p.detail;
}

// ------------------------------------------------------------------ values (422)

TEST(ParsePlanRequest, StepZeroIsAnInvalidArgument) {
  json request = coarse_request();
  request["search"]["step_deg"] = 0;
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(slug(p), "invalid-argument");
  EXPECT_EQ(p.pointer, "/search/step_deg");
  EXPECT_TRUE(mentions(p.detail, "step_deg")) << p.detail;
}

TEST(ParsePlanRequest, FromAfterToIsAnInvalidArgument) {
  json request = coarse_request();
  request["search"]["from_deg"] = 200;
  request["search"]["to_deg"] = 100;
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/search/from_deg");
  EXPECT_TRUE(mentions(p.detail, "must not exceed")) << p.detail;
}

TEST(ParsePlanRequest, CoreRangeErrorsPointAtTheField) {
  const std::pair<json, std::string> cases[] = {
      {{{"quality", {{"s_ind", 0}}}}, "/quality/s_ind"},
      {{{"hand", {{"link_length_mm", {{"palm", 1e308}}}}}}, "/hand/link_length_mm/palm"},
      {{{"hand", {{"joint_limits_deg", {{"thumb_distal", {50, 10}}}}}}},
       "/hand/joint_limits_deg/thumb_distal"},
      {{{"hand", {{"strip_mm", 0.01}}}}, "/hand/strip_mm"},
      {{{"generator", {{"beta", 0.1}}}}, "/generator/beta"},
      {{{"generator", {{"max_iterations", 1e12}}}}, "/generator/max_iterations"},
      {{{"alternatives", 1000}}, "/alternatives"},
      {{{"resolution_mm", 5}}, "/resolution_mm"},  // coarser than the 3 mm strip
      {{{"raster", {{"supersample", 3}}}}, "/raster/supersample"},
  };
  for (const auto& [extra, pointer] : cases) {
    json request = coarse_request();
    request.update(extra);
    const Problem p = plan_problem(request);
    EXPECT_EQ(p.status, 422) << extra.dump();
    EXPECT_EQ(p.pointer, pointer) << extra.dump() << ": " << p.detail;
  }
}

TEST(ParsePlanRequest, VertexCountIsCapped) {
  RequestLimits limits;
  limits.max_vertices = 10;
  const Problem p = plan_problem({{"object", {{"polygon", disc_polygon(60, 11)}}}}, limits);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/object/polygon");
  EXPECT_TRUE(mentions(p.detail, "11 vertices; the limit is 10")) << p.detail;
  EXPECT_TRUE(parse_plan_request({{"object", {{"polygon", disc_polygon(60, 10)}}}}, limits).ok());
}

TEST(ParsePlanRequest, ValueGivenTwiceMustAgree) {
  json request = coarse_request();
  request["resolution_mm"] = 0.5;
  request["raster"] = {{"resolution_mm", 1.0}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/raster/resolution_mm");
  request["raster"]["resolution_mm"] = 0.5;
  EXPECT_TRUE(parse_plan_request(request).ok());
  request["search"]["alternatives"] = 4;
  request["alternatives"] = 2;
  EXPECT_EQ(plan_problem(request).pointer, "/search/alternatives");
}

TEST(ParsePlanRequest, DerivedHandFieldsMustMatch) {
  json request = coarse_request();
  request["hand"] = {{"link_length_mm", {{"palm", 100}}}, {"max_object_extent_mm", 160}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/hand/max_object_extent_mm");
  EXPECT_TRUE(mentions(p.detail, "180")) << p.detail;  // 100 + 45 + 35
  request["hand"]["max_object_extent_mm"] = 180;
  EXPECT_TRUE(parse_plan_request(request).ok());
}

TEST(ParsePlanRequest, QualityUnitsAreFixed) {
  json request = coarse_request();
  request["quality"] = {{"angle_unit", "rad"}};
  EXPECT_EQ(plan_problem(request).pointer, "/quality/angle_unit");
}

TEST(ParsePlanRequest, ShapeErrorsWinOverValueErrors) {
  json request = coarse_request();
  request["search"]["step_deg"] = "x";
  request["hand"] = {{"max_object_extent_mm", 1}};
  const Problem p = plan_problem(request);
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/search/step_deg");
  EXPECT_EQ(p.errors.size(), 2u);
}

// ------------------------------------------------------------------ JSON text

TEST(ParseJsonText, AcceptsAnObject) {
  auto r = parse_json_text(R"({"a": [1, 2.5, "x"]})");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)["a"][1], 2.5);
}

TEST(ParseJsonText, SyntaxErrorGivesThePosition) {
  auto r = parse_json_text("{\"object\": {\"polygon\": [[0, 0],\n [1, }}");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
  EXPECT_EQ(slug(r.error()), "malformed-json");
  EXPECT_TRUE(mentions(r.error().detail, "line 2")) << r.error().detail;
}

TEST(ParseJsonText, EmptyBody) {
  auto r = parse_json_text("");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
}

TEST(ParseJsonText, NestingIsLimited) {
  RequestLimits limits;
  limits.max_depth = 8;
  EXPECT_TRUE(parse_json_text("[[[[[[[[1]]]]]]]]", limits).ok());  // 8 levels
  auto r = parse_json_text("[[[[[[[[[1]]]]]]]]]", limits);         // 9 levels
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
  EXPECT_TRUE(mentions(r.error().detail, "deeper than 8")) << r.error().detail;
  const std::string deep(100000, '[');
  EXPECT_FALSE(parse_json_text(deep).ok());  // default limit, no stack exhaustion
}

TEST(ParseJsonText, RepeatedKeyIsRejected) {
  auto r = parse_json_text(R"({"search": {"step_deg": 1, "step_deg": 2}})");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(mentions(r.error().detail, "\"step_deg\" appears twice")) << r.error().detail;
  EXPECT_TRUE(
      parse_json_text(R"({"a": {"k": 1}, "b": {"k": 2}})").ok());  // same key, other objects
}

TEST(ParseJsonText, NumberBeyondDoubleIsRejected) {
  auto r = parse_json_text(R"({"resolution_mm": 1e400})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
}

// ------------------------------------------------------------------ evaluate

json pose_json(double x, double y, double angle, json index = {0, 0, 0}, json thumb = {0, 0}) {
  return {{"palm", {{"x", x}, {"y", y}, {"angle_deg", angle}}},
          {"joints_deg", {{"index", std::move(index)}, {"thumb", std::move(thumb)}}}};
}

TEST(ParseEvaluateRequest, ReadsPoses) {
  const json request = {{"object", {{"polygon", disc_polygon()}}},
                        {"poses", {pose_json(1, -40, 90, {10, 20, 30}, {40, 50})}}};
  auto r = parse_evaluate_request(request);
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  ASSERT_EQ(r->poses.size(), 1u);
  const HandPose& p = r->poses[0];
  EXPECT_EQ(p.palm, (Vec2{1, -40}));
  EXPECT_EQ(p.palm_angle_deg, 90);
  EXPECT_EQ(p.joint_deg, (std::array<double, kLinkCount>{10, 20, 30, 0, 40, 50}));
}

TEST(ParseEvaluateRequest, PoseShapeErrors) {
  json pose = pose_json(0, -40, 90);
  pose["palm"].erase("angle_deg");
  pose["joints_deg"]["thumb"] = {1, 2, 3};
  const json request = {{"object", {{"polygon", disc_polygon()}}}, {"poses", {pose}}};
  auto r = parse_evaluate_request(request);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 400);
  std::vector<std::string> pointers;
  for (const FieldError& e : r.error().errors) pointers.push_back(e.pointer);
  EXPECT_EQ(pointers,
            (std::vector<std::string>{"/poses/0/palm/angle_deg", "/poses/0/joints_deg/thumb"}));
}

TEST(ParseEvaluateRequest, JointsOutsideTheLimitsAreInvalid) {
  const json request = {{"object", {{"polygon", disc_polygon()}}},
                        {"poses", {pose_json(0, -40, 90), pose_json(0, -40, 90, {0, 95, 0})}}};
  auto r = parse_evaluate_request(request);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 422);
  EXPECT_EQ(r.error().pointer, "/poses/1/joints_deg/index/1");
}

TEST(ParseEvaluateRequest, NeedsPoses) {
  json request = {{"object", {{"polygon", disc_polygon()}}}};
  auto r = parse_evaluate_request(request);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/poses");
  request["poses"] = json::array();
  r = parse_evaluate_request(request);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().status, 422);
}

TEST(ParseEvaluateRequest, SearchIsUnknownToEvaluate) {
  const json request = {{"object", {{"polygon", disc_polygon()}}},
                        {"poses", {pose_json(0, -40, 90)}},
                        {"search", {{"step_deg", 1}}}};
  auto r = parse_evaluate_request(request);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/search");
}

// ------------------------------------------------------------------ simple polygons

json polygon_request(const json& polygon) {
  return {{"object", {{"polygon", polygon}}}};
}

TEST(ParsePlanRequest, ABowTieIsRefusedNamingTheCrossingEdges) {
  const Problem p = plan_problem(polygon_request({{0, 0}, {70, 50}, {70, 0}, {0, 60}}));
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(slug(p), "degenerate-object");
  EXPECT_EQ(p.pointer, "/object/polygon");
  EXPECT_TRUE(
      mentions(p.detail, "edge 0 (vertex 0 -> 1) crosses or touches edge 2 (vertex 2 -> 3)"))
      << p.detail;
}

TEST(ParsePlanRequest, ARepeatedVertexIsRefusedNamingBoth) {
  // A figure eight: two squares meeting at (40, 40), vertices 2 and 6.
  const Problem p = plan_problem(polygon_request(
      {{0, 0}, {40, 0}, {40, 40}, {80, 40}, {80, 80}, {40, 80}, {40, 40}, {0, 40}}));
  EXPECT_EQ(slug(p), "degenerate-object");
  EXPECT_TRUE(mentions(p.detail, "vertex 2 and vertex 6")) << p.detail;
}

TEST(ParsePlanRequest, AVertexOnAnotherEdgeIsRefused) {
  // Vertex 4 (20, 0) lies on edge 0.
  const Problem p =
      plan_problem(polygon_request({{0, 0}, {40, 0}, {40, 40}, {30, 40}, {20, 0}, {0, 40}}));
  EXPECT_EQ(slug(p), "degenerate-object");
  EXPECT_TRUE(mentions(p.detail, "edge 0 (vertex 0 -> 1)")) << p.detail;
}

TEST(ParsePlanRequest, ASpikeThatFoldsBackIsRefused) {
  const Problem p = plan_problem(polygon_request({{0, 0}, {60, 0}, {30, 0}, {30, 40}}));
  EXPECT_EQ(slug(p), "degenerate-object");
  EXPECT_TRUE(mentions(p.detail, "crosses or touches")) << p.detail;
}

TEST(ParsePlanRequest, TheClosingEdgeIsNamedWithItsVertices) {
  // Edge 4 (vertex 4 -> 0, x = 30 from y = 40 down to -10) crosses edge 1 only.
  const Problem p = plan_problem(polygon_request({{30, -10}, {0, 0}, {40, 0}, {40, 40}, {30, 40}}));
  EXPECT_TRUE(
      mentions(p.detail, "edge 1 (vertex 1 -> 2) crosses or touches edge 4 (vertex 4 -> 0)"))
      << p.detail;
}

TEST(ParsePlanRequest, SimplePolygonsPassTheCheck) {
  // Consecutive repeats, a closing repeat, collinear vertices, vertical edges and a concave
  // comb are all simple.
  const json ok[] = {
      {{0, 0}, {0, 0}, {70, 0}, {70, 50}, {0, 50}, {0, 0}},
      {{0, 0}, {35, 0}, {70, 0}, {70, 50}, {0, 50}},
      {{0, 0},
       {60, 0},
       {60, 40},
       {50, 40},
       {50, 10},
       {40, 10},
       {40, 40},
       {30, 40},
       {30, 10},
       {20, 10},
       {20, 40},
       {0, 40}},
  };
  for (const json& polygon : ok) {
    EXPECT_TRUE(parse_plan_request(polygon_request(polygon), {}).ok()) << polygon.dump();
  }
  EXPECT_TRUE(parse_plan_request(polygon_request(disc_polygon(60, 4096)), {}).ok());
}

TEST(ParsePlanRequest, TheCheckIsFastOnTheVertexLimit) {
  // 100000 vertices of a disc, and a 100000-vertex star whose spikes all cross the middle.
  const RequestLimits limits;
  json disc = json::array(), star = json::array();
  const std::size_t n = limits.max_vertices;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = 2 * 3.14159265358979323846 * static_cast<double>(k) / static_cast<double>(n);
    disc.push_back({50 * std::cos(a), 50 * std::sin(a)});
    const double r = k % 2 == 0 ? 50.0 : 1.0;
    const double b = 3.14159265358979323846 * static_cast<double>(k) / 2.0;  // spikes every 90°
    star.push_back({r * std::cos(a + b), r * std::sin(a + b)});
  }
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(parse_plan_request(polygon_request(disc), limits).ok());
  const auto star_result = parse_plan_request(polygon_request(star), limits);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(star_result.ok());
  EXPECT_LT(s, 5.0);
}

// ------------------------------------------------------------------ problem details

TEST(ProblemJson, IsRfc9457WithErrors) {
  json request = coarse_request();
  request["search"]["step_deg"] = "1";
  const json j = to_json(plan_problem(request));
  EXPECT_EQ(j["type"], "/problems/invalid-request");
  EXPECT_EQ(j["status"], 400);
  EXPECT_TRUE(j["title"].is_string());
  EXPECT_TRUE(j["detail"].is_string());
  EXPECT_EQ(j["pointer"], "/search/step_deg");
  ASSERT_EQ(j["errors"].size(), 1u);
  EXPECT_EQ(j["errors"][0]["pointer"], "/search/step_deg");
}

TEST(ProblemJson, CoreCodesMapToStatuses) {
  EXPECT_EQ(http_status(ErrorCode::kInvalidArgument), 422);
  EXPECT_EQ(http_status(ErrorCode::kDegenerateObject), 422);
  EXPECT_EQ(http_status(ErrorCode::kObjectTooLarge), 422);
  EXPECT_EQ(http_status(ErrorCode::kObjectTooSmall), 422);
  EXPECT_EQ(http_status(ErrorCode::kCancelled), 503);
  const Problem p = problem_from_error({ErrorCode::kObjectTooLarge, "too big"}, "/object/polygon");
  EXPECT_EQ(p.type, "/problems/object-too-large");
  EXPECT_EQ(p.detail, "too big");
  EXPECT_EQ(to_json(p)["pointer"], "/object/polygon");
}

}  // namespace
}  // namespace grasp::api

// ------------------------------------------------------------------ obstacles

namespace grasp::api {
namespace {

json square_at(double x, double y, double side = 10) {
  return {{x, y}, {x + side, y}, {x + side, y + side}, {x, y + side}};
}

TEST(ParseObstacles, ReadsPolygonsInTheObjectsUnits) {
  json request = coarse_request();
  request["units"] = "cm";
  request["object"]["polygon"] = {{0, 0}, {5, 0}, {5, 3}, {0, 3}};
  request["obstacles"] = {square_at(7, 0, 1), square_at(-3, 0, 1)};
  auto r = parse_plan_request(request);
  ASSERT_TRUE(r.ok()) << to_json(r.error()).dump();
  ASSERT_EQ(r->obstacles.size(), 2u);
  EXPECT_EQ(r->obstacles[0][1], (Vec2{80, 0}));
}

TEST(ParseObstacles, BadObstaclesAreProblemsWithAPointer) {
  struct Case {
    json obstacles;
    const char* slug;
    const char* pointer;
  };
  const json bow_tie = {{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  const json line = {{0, 0}, {5, 0}, {10, 0}};
  const Case cases[] = {
      {json::object(), "invalid-request", "/obstacles"},
      {json::array({json::array({{0, 0}, {1, 0}})}), "invalid-request", "/obstacles/0"},
      {json::array({square_at(0, 0), json::array({{0, 0}, {1, "x"}, {2, 2}})}), "invalid-request",
       "/obstacles/1/1/1"},
      {json::array({square_at(0, 0), bow_tie}), "invalid-argument", "/obstacles/1"},
      {json::array({line}), "invalid-argument", "/obstacles/0"},
      {json::array({json::array({{0, 0}, {1e9, 0}, {0, 1e9}})}), "invalid-argument",
       "/obstacles/0"},
  };
  for (const Case& c : cases) {
    json request = coarse_request();
    request["obstacles"] = c.obstacles;
    const Problem p = plan_problem(request);
    EXPECT_EQ(slug(p), c.slug) << c.obstacles.dump() << ": " << p.detail;
    EXPECT_EQ(p.pointer, c.pointer) << c.obstacles.dump() << ": " << p.detail;
  }
}

TEST(ParseObstacles, TooManyObstaclesOrVerticesAreRefusedBeforeReadingThem) {
  RequestLimits limits;
  limits.max_obstacles = 3;
  limits.max_obstacle_vertices = 10;
  json request = coarse_request();
  request["obstacles"] = json::array();
  for (int k = 0; k < 4; ++k) request["obstacles"].push_back(square_at(100 + 20 * k, 0));
  Problem p = plan_problem(request, limits);
  EXPECT_EQ(slug(p), "invalid-argument");
  EXPECT_TRUE(mentions(p.detail, "limit is 3")) << p.detail;
  request["obstacles"] = {square_at(100, 0), square_at(120, 0), square_at(140, 0)};
  p = plan_problem(request, limits);
  EXPECT_TRUE(mentions(p.detail, "12 vertices")) << p.detail;
}

}  // namespace
}  // namespace grasp::api
