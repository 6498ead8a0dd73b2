#include "grasp/api/plan_input.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "api_fixtures.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"

namespace grasp::api {
namespace {

using nlohmann::json;
using testing::coarse_request;
using testing::slug;

json polygon_json(const Polygon& p) {
  json out = json::array();
  for (const Vec2& v : p) out.push_back({v.x, v.y});
  return out;
}

Polygon rectangle(double x, double y, double w, double h) {
  return {{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}};
}

/// A decoder that finds fixed rectangles (mm) and says so in its info.
ImageDecoder rectangles(std::vector<Polygon> parts, double ppm = 4) {
  return [parts = std::move(parts), ppm](const ImageInput& in) -> ApiResult<DecodedImage> {
    auto found = [&](const Polygon& p) {
      return DecodedImage{p,   {{"options", in.options}, {"media_type", in.media_type}},
                          ppm, {"a warning of the image"},
                          {},  {},
                          {}};
    };
    DecodedImage out = found(parts.front());
    if (in.options.value("objects", "") == "all") {
      for (const Polygon& p : parts) out.objects.push_back(found(p));
    }
    return out;
  };
}

// ------------------------------------------------------------------ bodies

TEST(PlanInput, JsonBodyWithAPolygonIsItsRequest) {
  const json sent = coarse_request();
  auto body = read_json_body(sent.dump());
  ASSERT_TRUE(body.ok()) << body.error().detail;
  EXPECT_EQ(body->request, sent);
  EXPECT_FALSE(body->image);
  // Whatever is not an image object is left to parse_plan_request to judge.
  for (const char* text : {"[1, 2]", R"({"object": 3})", R"({"object": {"polygon": 3}})"}) {
    auto other = read_json_body(text);
    ASSERT_TRUE(other.ok()) << text;
    EXPECT_EQ(other->request, json::parse(text));
    EXPECT_FALSE(other->image) << text;
  }
  EXPECT_EQ(slug(read_json_body("{\"object\": ").error()), "malformed-json");
}

TEST(PlanInput, JsonBodyImageIsDecodedFromBase64WithItsOptions) {
  // "Zm9vYmFy" is "foobar"; the object's other fields are the image options.
  auto plain = read_json_body(
      R"({"object": {"image": "Zm9vYmFy", "pixels_per_mm": 4}, "search": {"step_deg": 5}})");
  ASSERT_TRUE(plain.ok()) << plain.error().detail;
  ASSERT_TRUE(plain->image);
  EXPECT_EQ(plain->image->bytes, "foobar");
  EXPECT_EQ(plain->image->media_type, "");
  EXPECT_EQ(plain->image->options, json({{"pixels_per_mm", 4}}));
  EXPECT_EQ(plain->request, json({{"search", {{"step_deg", 5}}}})) << "the image replaces object";

  auto url = read_json_body(R"({"object": {"image": "data:Image/PNG;base64,Zm9v"}})");
  ASSERT_TRUE(url.ok()) << url.error().detail;
  EXPECT_EQ(url->image->bytes, "foo");
  EXPECT_EQ(url->image->media_type, "image/png");
  EXPECT_EQ(url->image->options, json::object());
  EXPECT_EQ(url->request, json::object());
}

TEST(PlanInput, JsonBodyRefusesAnImageItCannotRead) {
  const std::pair<const char*, const char*> cases[] = {
      {R"({"object": {"image": 7}})", "/object/image"},
      {R"({"object": {"image": "Zm9v!"}})", "/object/image"},
      {R"({"object": {"image": "data:image/png,Zm9v"}})", "/object/image"},
      {R"({"object": {"image": "Zm9v", "polygon": [[0, 0], [1, 0], [0, 1]]}})", "/object"},
  };
  for (const auto& [text, pointer] : cases) {
    auto body = read_json_body(text);
    ASSERT_FALSE(body.ok()) << text;
    EXPECT_EQ(body.error().status, 400) << text;
    EXPECT_EQ(slug(body.error()), "invalid-request") << text;
    EXPECT_EQ(body.error().pointer, pointer) << text;
  }
}

TEST(PlanInput, RawBodyQueryNamesGoWhereTheyBelong) {
  auto body = read_raw_image_body("bytes", "image/png",
                                  {{"alternatives", "2"},
                                   {"fit_mm", "60"},
                                   {"objects", "all"},
                                   {"order", "clearing"},
                                   {"step_deg", "5"}});
  ASSERT_TRUE(body.ok()) << body.error().detail;
  EXPECT_EQ(body->request, (json{{"alternatives", 2}, {"search", {{"step_deg", 5}}}}));
  ASSERT_TRUE(body->image);
  EXPECT_EQ(body->image->bytes, "bytes");
  EXPECT_EQ(body->image->media_type, "image/png");
  EXPECT_EQ(body->image->options,
            (json{{"fit_mm", 60}, {"objects", "all"}, {"order", "clearing"}}));
}

TEST(PlanInput, RawBodyRefusesUnknownRepeatedAndTextParameters) {
  auto unknown = read_raw_image_body("b", "image/png", {{"serch", "1"}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().status, 400);
  EXPECT_NE(unknown.error().detail.find("unknown query parameter serch; a raw image body takes "
                                        "pixels_per_mm, fit_mm, alternatives"),
            std::string::npos)
      << unknown.error().detail;
  auto twice = read_raw_image_body("b", "image/png", {{"fit_mm", "1"}, {"fit_mm", "2"}});
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.error().detail.find("given more than once"), std::string::npos);
  auto text = read_raw_image_body("b", "image/png", {{"step_deg", "five"}});
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().detail.find("must be a number, got \"five\""), std::string::npos);
}

TEST(PlanInput, CameraIsAnImageOptionInTheQueryAndInMultipart) {
  const std::string camera = R"({"homography": [[0.25, 0, 0], [0, 0.25, 0], [0, 0, 1]]})";
  auto body = read_raw_image_body("bytes", "image/png", {{"camera", camera}, {"step_deg", "5"}});
  ASSERT_TRUE(body.ok()) << body.error().detail;
  EXPECT_EQ(body->image->options, (json{{"camera", json::parse(camera)}}));
  auto text = read_raw_image_body("b", "image/png", {{"camera", "4"}});
  ASSERT_FALSE(text.ok());
  EXPECT_EQ(text.error().status, 400);
  EXPECT_NE(text.error().detail.find("camera must be a JSON object"), std::string::npos);
  auto multipart = read_multipart_body(
      {{"options", "", R"({"camera": )" + camera + "}"}, {"image", "image/png", "PNG..."}});
  ASSERT_TRUE(multipart.ok()) << multipart.error().detail;
  EXPECT_EQ(multipart->image->options, (json{{"camera", json::parse(camera)}}));
}

TEST(PlanInput, MultipartTakesTheImagePartAndFlatOrNestedOptions) {
  const std::string options = R"({"pixels_per_mm": 4, "step_deg": 5, "image": {"threshold": 90},
                                  "alternatives": 1})";
  auto body = read_multipart_body({{"options", "", options}, {"image", "image/png", "PNG..."}});
  ASSERT_TRUE(body.ok()) << body.error().detail;
  EXPECT_EQ(body->request, (json{{"alternatives", 1}, {"search", {{"step_deg", 5}}}}));
  ASSERT_TRUE(body->image);
  EXPECT_EQ(body->image->bytes, "PNG...");
  EXPECT_EQ(body->image->options, (json{{"pixels_per_mm", 4}, {"threshold", 90}}));
}

TEST(PlanInput, MultipartRefusesWhatItCannotPlan) {
  const auto problem = [](std::vector<FormPart> parts) {
    auto r = read_multipart_body(parts);
    EXPECT_FALSE(r.ok());
    return r.ok() ? Problem{} : r.error();
  };
  EXPECT_NE(problem({{"image", "image/png", "x"}, {"extra", "", "{}"}})
                .detail.find("unknown multipart part \"extra\""),
            std::string::npos);
  EXPECT_NE(problem({{"options", "", "{}"}}).detail.find("exactly one \"image\" file part"),
            std::string::npos);
  EXPECT_NE(problem({{"image", "", "x"}, {"image", "", "y"}}).detail.find("exactly one"),
            std::string::npos);
  EXPECT_NE(problem({{"image", "", "x"}, {"options", "", "[1]"}}).detail.find("JSON object"),
            std::string::npos);
  EXPECT_EQ(problem({{"image", "", "x"}, {"options", "", R"({"object": {}})"}}).pointer, "/object");
  const Problem twice = problem(
      {{"image", "", "x"}, {"options", "", R"({"step_deg": 5, "search": {"step_deg": 6}})"}});
  EXPECT_EQ(twice.status, 400);
  EXPECT_NE(twice.detail.find("options step_deg is given twice"), std::string::npos)
      << twice.detail;
  EXPECT_EQ(slug(problem({{"image", "", "x"}, {"options", "", "{"}})), "malformed-json");
}

// ------------------------------------------------------------------ typed requests

/// The typed request of an outline equals the one parsed from the JSON with that polygon and
/// those obstacles: the same polygon, obstacles, params and hash.
TEST(PlanInput, AnOutlineParsesLikeTheSamePolygonSentAsJson) {
  const Polygon outline = rectangle(10.25, 20.5, 50, 30);
  const std::vector<Polygon> extra = {rectangle(70, 18, 40, 34), rectangle(124, 20, 44, 30)};
  const json fields = {{"search", {{"step_deg", 10}}},
                       {"obstacles", {polygon_json(rectangle(-30, 0, 5, 5))}},
                       {"closure", {{"mu", 0.3}}}};
  json sent = fields;
  sent["object"] = {{"polygon", polygon_json(outline)}};
  for (const Polygon& p : extra) sent["obstacles"].push_back(polygon_json(p));
  auto typed = parse_plan_request(fields, outline, extra);
  auto from_json = parse_plan_request(sent);
  ASSERT_TRUE(typed.ok()) << typed.error().detail;
  ASSERT_TRUE(from_json.ok()) << from_json.error().detail;
  EXPECT_EQ(typed->polygon, from_json->polygon);
  EXPECT_EQ(typed->obstacles, from_json->obstacles);
  EXPECT_EQ(typed->obstacles.size(), 3u);
  EXPECT_EQ(params_json(typed->params), params_json(from_json->params));
  EXPECT_EQ(typed->closure_mu, from_json->closure_mu);
  EXPECT_EQ(prepare_plan(*typed)->contour_hash, prepare_plan(sent)->contour_hash);
}

TEST(PlanInput, AnOutlineGetsTheProblemsOfTheSamePolygonSentAsJson) {
  RequestLimits limits;
  limits.max_obstacles = 2;
  limits.max_vertices = 5;
  const Polygon bow_tie = {{0, 0}, {40, 30}, {40, 0}, {0, 20}};  // edges 0 and 2 cross
  const std::vector<std::pair<Polygon, std::vector<Polygon>>> cases = {
      {bow_tie, {}},                                                                // not simple
      {rectangle(0, 0, 50, 30), {rectangle(60, 0, 5, 5), rectangle(70, 0, 5, 5)}},  // 3 > 2
      {{{0, 0}, {10, 0}, {20, 0}, {30, 0}, {30, 9}, {0, 9}}, {}},  // 6 vertices > 5
  };
  for (const bool bad_hand : {false, true}) {
    json fields = {{"search", {{"step_deg", 10}}},
                   {"obstacles", {polygon_json(rectangle(-30, 0, 5, 5))}}};
    if (bad_hand) fields["hand"] = {{"strip_mm", -1}};
    for (const auto& [outline, extra] : cases) {
      json sent = fields;
      sent["object"] = {{"polygon", polygon_json(outline)}};
      for (const Polygon& p : extra) sent["obstacles"].push_back(polygon_json(p));
      auto typed = parse_plan_request(fields, outline, extra, limits);
      auto from_json = parse_plan_request(sent, limits);
      ASSERT_FALSE(from_json.ok()) << sent.dump();
      ASSERT_FALSE(typed.ok()) << sent.dump();
      EXPECT_EQ(to_json(typed.error()), to_json(from_json.error())) << sent.dump();
    }
  }
}

// ------------------------------------------------------------------ plan_input

TEST(PlanInput, APolygonBodyIsParsedAsItsRequest) {
  auto input = plan_input({coarse_request(), std::nullopt}, rectangles({rectangle(0, 0, 1, 1)}));
  ASSERT_TRUE(input.ok()) << input.error().detail;
  EXPECT_FALSE(input->image);
  EXPECT_TRUE(input->scene.empty());
  EXPECT_EQ(input->request.polygon.size(), 64u);
}

TEST(PlanInput, AnImageIsPlannedAsTheOutlineItsDecoderFound) {
  const Polygon found = rectangle(2, 3, 50, 30);
  PlanBody body{{{"search", {{"step_deg", 10}}}},
                ImageInput{"bytes", "image/png", {{"pixels_per_mm", 4}}}};
  auto input = plan_input(body, rectangles({found}));
  ASSERT_TRUE(input.ok()) << input.error().detail;
  EXPECT_EQ(input->request.polygon, found);
  EXPECT_EQ(input->request.params.search.step_deg, 10);
  ASSERT_TRUE(input->image);
  EXPECT_EQ(input->image->info["media_type"], "image/png");
  EXPECT_EQ(input->image->warnings, std::vector<std::string>{"a warning of the image"});

  body.request["units"] = "cm";
  auto units = plan_input(body, rectangles({found}));
  ASSERT_FALSE(units.ok());
  EXPECT_EQ(units.error().pointer, "/units");
  body.request["units"] = "mm";
  EXPECT_TRUE(plan_input(body, rectangles({found})).ok());

  const ImageDecoder refuses = [](const ImageInput&) -> ApiResult<DecodedImage> {
    return make_problem(422, "invalid-image", "not an image");
  };
  EXPECT_EQ(slug(plan_input(body, refuses).error()), "invalid-image");
}

TEST(PlanInput, ASceneHasOneRequestPerPartWithTheOthersAsObstacles) {
  const std::vector<Polygon> parts = {rectangle(10, 20, 50, 30), rectangle(72, 18, 40, 34),
                                      rectangle(124, 20, 2, 2)};
  const Polygon sent = rectangle(0, 60, 5, 5);
  PlanBody body{{{"obstacles", {polygon_json(sent)}}, {"search", {{"step_deg", 10}}}},
                ImageInput{"bytes", "image/png", {{"objects", "all"}}}};
  auto input = plan_input(body, rectangles(parts));
  ASSERT_TRUE(input.ok()) << input.error().detail;
  ASSERT_EQ(input->scene.size(), 3u);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ScenePart& part = input->scene[k];
    ASSERT_TRUE(part.request.ok()) << part.request.error().detail;
    EXPECT_EQ(part.request->polygon, parts[k]);
    ASSERT_EQ(part.request->obstacles.size(), 3u);
    EXPECT_EQ(part.request->obstacles[0], sent) << "the request's own obstacles come first";
    EXPECT_EQ(part.request->obstacles[1], parts[k == 0 ? 1 : 0]);
    EXPECT_EQ(part.request->obstacles[2], parts[k == 2 ? 1 : 2]);
    EXPECT_TRUE(part.image.objects.empty());
  }
  // A scene is refused where one object is scored.
  auto evaluate = decode_image(*body.image, rectangles(parts), body.request, false);
  ASSERT_FALSE(evaluate.ok());
  EXPECT_EQ(evaluate.error().pointer, "/object/objects");
}

// ------------------------------------------------------------------ evaluate_input

/// A pose of docs/api.md's evaluate example (a 70 x 50 rectangle).
json example_pose() {
  return {{"palm", {{"x", 35}, {"y", -4}, {"angle_deg", 90}}},
          {"joints_deg", {{"index", {0, 60, 80}}, {"thumb", {30, 85}}}}};
}

TEST(PlanInput, AnImageIsEvaluatedLikeItsOutlineSentAsJson) {
  const Polygon outline = rectangle(0, 0, 70, 50);
  const json fields = {{"poses", {example_pose()}}, {"closure", {{"mu", 0.3}}}};
  json sent = fields;
  sent["object"] = {{"polygon", polygon_json(outline)}};
  auto input = evaluate_input({fields, ImageInput{"bytes", "image/png", json::object()}},
                              rectangles({outline}));
  ASSERT_TRUE(input.ok()) << input.error().detail;
  ASSERT_TRUE(input->image);
  EXPECT_EQ(input->image->info["media_type"], "image/png");
  EXPECT_EQ(input->request.polygon, outline);
  EXPECT_EQ(input->request.closure_mu, 0.3);
  auto typed = evaluate_parsed(input->request);
  auto from_json = run_evaluate(sent);
  ASSERT_TRUE(typed.ok()) << typed.error().detail;
  ASSERT_TRUE(from_json.ok()) << from_json.error().detail;
  json a = *typed, b = *from_json;
  a.erase("timing_ms");
  b.erase("timing_ms");
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.at("grasps").size(), 1u);
  EXPECT_TRUE(a.at("grasps").at(0).contains("q"));

  // A polygon body is its EVALUATE; a pose beyond the joint limits is the same problem both ways.
  auto polygon = evaluate_input({sent, std::nullopt}, rectangles({outline}));
  ASSERT_TRUE(polygon.ok()) << polygon.error().detail;
  EXPECT_FALSE(polygon->image);
  EXPECT_EQ(polygon->request.polygon, outline);
  json bent = fields;
  bent["poses"][0]["joints_deg"]["index"][1] = 170;
  json bent_sent = bent;
  bent_sent["object"] = sent["object"];
  auto image_problem =
      evaluate_input({bent, ImageInput{"bytes", "", json::object()}}, rectangles({outline}));
  auto json_problem = parse_evaluate_request(bent_sent);
  ASSERT_FALSE(image_problem.ok());
  ASSERT_FALSE(json_problem.ok());
  EXPECT_EQ(to_json(image_problem.error()), to_json(json_problem.error()));
}

TEST(PlanInput, EvaluateRefusesAScene) {
  const PlanBody body{{{"poses", {example_pose()}}},
                      ImageInput{"bytes", "image/png", {{"objects", "all"}}}};
  auto input =
      evaluate_input(body, rectangles({rectangle(0, 0, 70, 50), rectangle(80, 0, 70, 50)}));
  ASSERT_FALSE(input.ok());
  EXPECT_EQ(input.error().status, 422);
  EXPECT_EQ(input.error().pointer, "/object/objects");
}

// ------------------------------------------------------------------ answers

TEST(PlanInput, TheAnswerIsBuiltInTheImageFrameWithPalmsInPixels) {
  const Polygon outline = rectangle(12, 8, 60, 40);
  auto request =
      parse_plan_request({{"search", {{"step_deg", 30}}}, {"alternatives", 2}}, outline, {});
  ASSERT_TRUE(request.ok());
  auto plan = prepare_plan(*request);
  ASSERT_TRUE(plan.ok());
  auto result = plan_prepared(*plan, serial_executor());
  ASSERT_TRUE(result.ok()) << result.error().detail;
  json cached = *result;  // a results cache keeps the outline with it
  cached["object"]["polygon"] = polygon_json(plan->canonical.contour);

  const json plain = plan_answer(cached, plan->canonical.offset);
  json moved = translate_result(*result, plan->canonical.offset);
  EXPECT_EQ(plain, moved) << "a polygon's answer: moved, the stored outline left out";

  const DecodedImage image{outline, {{"format", "png"}}, 4.0, {"the image's"}, {}, {}, {}};
  const json out = plan_answer(cached, plan->canonical.offset, &image);
  EXPECT_EQ(out["image"], image.info);
  ASSERT_GE(out["warnings"].size(), 1u);
  EXPECT_EQ(out["warnings"][0], "the image's");
  EXPECT_EQ(out["warnings"].size(), 1 + moved["warnings"].size());
  ASSERT_EQ(out["alternatives"].size(), 2u);
  for (const json* g : {&out["best"], &out["alternatives"][0], &out["alternatives"][1]}) {
    EXPECT_EQ((*g)["palm_px"][0].get<double>(), 4.0 * (*g)["palm"]["x"].get<double>());
    EXPECT_EQ((*g)["palm_px"][1].get<double>(), 4.0 * (*g)["palm"]["y"].get<double>());
  }
  // Everything else is the polygon's answer.
  json bare = out;
  bare.erase("image");
  bare["warnings"] = moved["warnings"];
  bare["best"].erase("palm_px");
  for (json& g : bare["alternatives"]) g.erase("palm_px");
  EXPECT_EQ(bare, moved);
  EXPECT_FALSE(moved["best"].contains("palm_px"));

  // A calibrated camera: palm_px through its inverse map, not the scale.
  DecodedImage camera = image;
  camera.pixels_per_mm = 0;
  camera.mm_to_px = [](Vec2 mm) { return Vec2{100 + 2 * mm.x, 300 - 3 * mm.y}; };
  const json seen = plan_answer(cached, plan->canonical.offset, &camera);
  for (const json* g : {&seen["best"], &seen["alternatives"][0]}) {
    EXPECT_EQ((*g)["palm_px"][0].get<double>(), 100 + 2 * (*g)["palm"]["x"].get<double>());
    EXPECT_EQ((*g)["palm_px"][1].get<double>(), 300 - 3 * (*g)["palm"]["y"].get<double>());
  }
}

}  // namespace
}  // namespace grasp::api
