#include "grasp/api/plan_input.h"

#include <algorithm>
#include <array>

#include "base64.h"
#include "grasp/api/response.h"

namespace grasp::api {
namespace {

using nlohmann::json;

/// Where each shorthand name goes (plan_input.h).
constexpr std::array<std::string_view, 10> kShorthands = {
    "pixels_per_mm", "fit_mm",      "alternatives", "from_deg", "to_deg",
    "step_deg",      "deadline_ms", "objects",      "order",    "camera"};

/// The shorthand names whose values are words, not numbers.
bool text_shorthand(std::string_view name) {
  return name == "objects" || name == "order";
}

/// Puts one shorthand option where it belongs: image options, the request's top level, or
/// request.search. A name given both ways (e.g. step_deg and search.step_deg) is a 400.
std::optional<Problem> apply_shorthand(std::string_view name, json value, json& request,
                                       json& image_options, std::string_view where) {
  json* target = &request;
  if (name == "pixels_per_mm" || name == "fit_mm" || name == "camera" || text_shorthand(name)) {
    target = &image_options;
  } else if (name == "from_deg" || name == "to_deg" || name == "step_deg") {
    json& search = request["search"];
    if (search.is_null()) search = json::object();
    if (!search.is_object()) {
      return make_problem(400, "invalid-request", "search must be an object", "/search");
    }
    target = &search;
  }
  const std::string key(name);
  if (target->contains(key)) {
    return make_problem(
        400, "invalid-request",
        std::string(where) + key + " is given twice (flat and nested): give it once");
  }
  (*target)[key] = std::move(value);
  return std::nullopt;
}

std::string shorthand_list() {
  std::string list;
  for (const std::string_view name : kShorthands) {
    if (!list.empty()) list += ", ";
    list += name;
  }
  return list;
}

/// "palm_px": the grasp's palm (mm, image frame) in pixels.
void add_palm_px(json& grasp, double pixels_per_mm) {
  const json& palm = grasp.at("palm");
  grasp["palm_px"] = json::array(
      {palm.at("x").get<double>() * pixels_per_mm, palm.at("y").get<double>() * pixels_per_mm});
}

/// "palm_px" through a camera's inverse map.
void add_palm_px(json& grasp, const std::function<Vec2(Vec2)>& mm_to_px) {
  const json& palm = grasp.at("palm");
  const Vec2 px = mm_to_px({palm.at("x").get<double>(), palm.at("y").get<double>()});
  grasp["palm_px"] = json::array({px.x, px.y});
}

const FormPart* find_part(const std::vector<FormPart>& parts, std::string_view name) {
  const auto it =
      std::find_if(parts.begin(), parts.end(), [&](const FormPart& p) { return p.name == name; });
  return it == parts.end() ? nullptr : &*it;
}

/// The options part of a multipart body as a REQUEST's fields and image options.
std::optional<Problem> read_options_part(const FormPart* part, const RequestLimits& limits,
                                         json& request, json& image_options) {
  if (part != nullptr) {
    auto parsed = parse_json_text(part->content, limits);
    if (!parsed) return parsed.error();
    if (!parsed->is_object()) {
      return make_problem(
          400, "invalid-request",
          "the \"options\" part must be a JSON object, e.g. {\"pixels_per_mm\": 4}");
    }
    request = std::move(parsed).value();
  }
  if (request.contains("object")) {
    return make_problem(
        400, "invalid-request",
        "the object comes from the \"image\" part: drop \"object\" from the options", "/object");
  }
  if (const auto nested = request.find("image"); nested != request.end()) {
    if (!nested->is_object()) {
      return make_problem(400, "invalid-request",
                          "options.image must be an object of image options", "/image");
    }
    image_options = *nested;
    request.erase(nested);
  }
  // The query parameters' flat names work here too ({"pixels_per_mm": 4, "step_deg": 5}).
  for (const std::string_view name : kShorthands) {
    const auto p = request.find(std::string(name));
    if (p == request.end() || name == "alternatives" || name == "deadline_ms") continue;
    json value = *p;
    request.erase(p);
    if (auto problem = apply_shorthand(name, std::move(value), request, image_options, "options "))
      return problem;
  }
  return std::nullopt;
}

}  // namespace

ApiResult<PlanBody> read_json_body(std::string_view text, const RequestLimits& limits) {
  auto parsed = parse_json_text(text, limits);
  if (!parsed) return parsed.error();
  PlanBody out{std::move(parsed).value(), std::nullopt};
  if (!out.request.is_object()) return out;  // parse_*_request says what is wrong with it
  const auto object = out.request.find("object");
  if (object == out.request.end() || !object->is_object() || !object->contains("image")) return out;
  const json& text_field = (*object)["image"];
  if (!text_field.is_string()) {
    return make_problem(400, "invalid-request",
                        "object.image must be a base64 string of the image file", "/object/image");
  }
  if (object->contains("polygon")) {
    return make_problem(400, "invalid-request",
                        "give the object as a polygon or as an image, not both", "/object");
  }
  std::string media;
  auto bytes = detail::base64_decode(text_field.get_ref<const std::string&>(), &media);
  if (!bytes) {
    return make_problem(400, "invalid-request",
                        "object.image is not base64 (RFC 4648, optionally a data: URL): encode the "
                        "image file's bytes",
                        "/object/image");
  }
  json options = std::move(*object);
  options.erase("image");
  out.request.erase(object);
  out.image = ImageInput{std::move(*bytes), std::move(media), std::move(options)};
  return out;
}

ApiResult<PlanBody> read_multipart_body(const std::vector<FormPart>& parts,
                                        const RequestLimits& limits) {
  for (const FormPart& part : parts) {
    if (part.name != "image" && part.name != "options") {
      return make_problem(400, "invalid-request",
                          "unknown multipart part \"" + std::string(part.name) +
                              "\": send an \"image\" file part and "
                              "optionally an \"options\" JSON part");
    }
  }
  if (std::count_if(parts.begin(), parts.end(),
                    [](const FormPart& p) { return p.name == "image"; }) != 1) {
    return make_problem(400, "invalid-request",
                        "a multipart/form-data body needs exactly one \"image\" file part (curl -F "
                        "image=@part.png)");
  }
  PlanBody out;
  json image_options = json::object();
  if (auto p = read_options_part(find_part(parts, "options"), limits, out.request, image_options))
    return *p;
  const FormPart* image = find_part(parts, "image");
  out.image = ImageInput{std::string(image->content), std::string(image->media_type),
                         std::move(image_options)};
  return out;
}

ApiResult<PlanBody> read_raw_image_body(
    std::string bytes, std::string media_type,
    const std::vector<std::pair<std::string, std::string>>& query) {
  PlanBody out;
  json image_options = json::object();
  for (const auto& [name, text] : query) {
    if (std::count_if(query.begin(), query.end(),
                      [&, &n = name](const auto& q) { return q.first == n; }) != 1) {
      return make_problem(400, "invalid-request",
                          "query parameter " + name + " is given more than once");
    }
    // objects=all|largest and order=q|clearing are words, camera a JSON object; every other
    // parameter is a number.
    const json value = text_shorthand(name) ? json(text) : json::parse(text, nullptr, false);
    if (name == "camera" && !value.is_object()) {
      return make_problem(400, "invalid-request",
                          "query parameter camera must be a JSON object, e.g. "
                          "camera={\"homography\":[[...],[...],[...]]} (URL-encoded), got \"" +
                              text + "\"");
    }
    if (!text_shorthand(name) && name != "camera" && !value.is_number()) {
      return make_problem(400, "invalid-request",
                          "query parameter " + name + " must be a number, got \"" + text + "\"");
    }
    if (std::find(kShorthands.begin(), kShorthands.end(), name) == kShorthands.end()) {
      return make_problem(
          400, "invalid-request",
          "unknown query parameter " + name + "; a raw image body takes " + shorthand_list());
    }
    if (auto problem = apply_shorthand(name, value, out.request, image_options, "query parameter "))
      return *problem;
  }
  out.image = ImageInput{std::move(bytes), std::move(media_type), std::move(image_options)};
  return out;
}

ApiResult<DecodedImage> decode_image(const ImageInput& image, const ImageDecoder& decode,
                                     const json& request, bool scene_allowed) {
  auto decoded = decode(image);
  if (!decoded) return decoded.error();
  if (!decoded->objects.empty() && !scene_allowed) {
    return make_problem(422, "invalid-argument",
                        "\"objects\": \"all\" plans a scene (POST /v1/grasps); evaluate "
                        "scores poses of one object: drop it",
                        "/object/objects");
  }
  if (const auto units = request.find("units"); units != request.end() && *units != "mm") {
    return make_problem(
        422, "invalid-argument",
        "an image is scaled by pixels_per_mm; \"units\" applies to polygons only: drop it",
        "/units");
  }
  return decoded;
}

ApiResult<PlanInput> plan_input(const PlanBody& body, const ImageDecoder& decode,
                                const RequestLimits& limits) {
  if (!body.image) {
    auto request = parse_plan_request(body.request, limits);
    if (!request) return request.error();
    return PlanInput{std::move(request).value(), std::nullopt, {}};
  }
  auto decoded = decode_image(*body.image, decode, body.request, true);
  if (!decoded) return decoded.error();
  const json& fields = body.request;  // without "object": the outline found takes its place
  PlanInput out;
  if (decoded->objects.empty()) {
    auto request = parse_plan_request(fields, decoded->polygon_mm, {}, limits);
    if (!request) return request.error();
    out.request = std::move(request).value();
    out.image = std::move(decoded).value();
    return out;
  }
  const std::vector<DecodedImage>& parts = decoded->objects;
  out.order = decoded->order;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    std::vector<Polygon> others;
    for (std::size_t j = 0; j < parts.size(); ++j) {
      if (j != k) others.push_back(parts[j].polygon_mm);
    }
    DecodedImage part = parts[k];
    part.objects.clear();
    out.scene.push_back(
        {parse_plan_request(fields, part.polygon_mm, others, limits), std::move(part)});
  }
  return out;
}

ApiResult<EvaluateInput> evaluate_input(const PlanBody& body, const ImageDecoder& decode,
                                        const RequestLimits& limits) {
  if (!body.image) {
    auto request = parse_evaluate_request(body.request, limits);
    if (!request) return request.error();
    return EvaluateInput{std::move(request).value(), std::nullopt};
  }
  auto decoded = decode_image(*body.image, decode, body.request, false);
  if (!decoded) return decoded.error();
  auto request = parse_evaluate_request(body.request, decoded->polygon_mm, limits);
  if (!request) return request.error();
  return EvaluateInput{std::move(request).value(), std::move(decoded).value()};
}

json plan_answer(const json& canonical_result, Vec2 offset, const DecodedImage* image) {
  json out = translate_result(canonical_result, offset);
  if (const auto o = out.find("object"); o != out.end() && o->is_object()) o->erase("polygon");
  if (image == nullptr) return out;
  if (image->mm_to_px) {
    add_palm_px(out.at("best"), image->mm_to_px);
    for (json& g : out.at("alternatives")) add_palm_px(g, image->mm_to_px);
  } else if (image->pixels_per_mm > 0) {
    add_palm_px(out.at("best"), image->pixels_per_mm);
    for (json& g : out.at("alternatives")) add_palm_px(g, image->pixels_per_mm);
  }
  json warnings = image->warnings;
  for (const json& w : out.value("warnings", json::array())) warnings.push_back(w);
  out["warnings"] = std::move(warnings);
  if (!image->info.is_null()) out["image"] = image->info;
  return out;
}

json plan_answer(const json& canonical_result, const PreparedPlan& plan,
                 const DecodedImage* image) {
  json out = plan_answer(canonical_result, plan.canonical.offset, image);
  if (plan.frame) {
    Polygon outline = plan.canonical.contour;
    for (Vec2& v : outline) v = v + plan.canonical.offset;
    add_poses_base(out, *plan.frame, outline, plan.params.generator.start_clearance_mm);
  }
  return out;
}

}  // namespace grasp::api
