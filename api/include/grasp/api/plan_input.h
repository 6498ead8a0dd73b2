#pragma once
/// Plan inputs as they arrive over HTTP (POST /v1/grasps, and the JSON of POST
/// /v1/grasps/evaluate), decoded into what the planner takes: the object's outline (a polygon
/// sent, or the one found in an image) with the request's options, typed. The body kinds
/// (docs/api.md, "Images"):
///
// clang-format off
///   application/json     a REQUEST (or EVALUATE); its "object" may be {"image": "<base64>",
///                        image options}: read_json_body decodes the base64
///   image/*, ...         a raw image; options as query parameters (the shorthand names below)
///   multipart/form-data  an "image" file part and an optional "options" JSON part (a REQUEST
///                        without "object", whose top level also takes the shorthand names)
// clang-format on
///
/// read_json_body / read_multipart_body / read_raw_image_body make a PlanBody (the request's
/// fields as JSON and the image); the server takes its own "deadline_ms" from them; plan_input
/// (evaluate_input) then decodes the image and parses the fields with its outline into a
/// PlanRequest (EvaluateRequest): no polygon goes through JSON, the same for every body kind. The
/// answer is built once, in the image's frame: plan_answer (below).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "grasp/api/problem.h"
#include "grasp/api/request.h"
#include "grasp/api/service.h"
#include "grasp/core/geometry.h"

namespace grasp::api {

/// An image to turn into the object's outline.
struct ImageInput {
  std::string bytes;
  std::string media_type;  ///< "image/png", ...; "" when the sender did not say (JSON base64)
  /// Image options as sent: JSON input {"object": {"image", ...}}: the object's other fields;
  /// multipart: the "options" part's "image" object plus its flat image names; a raw body: the
  /// query parameters pixels_per_mm, fit_mm and objects.
  nlohmann::json options;
};

/// The order of a scene's parts (scene.h): "q" (each against all the others, by best Q) or
/// "clearing" (picked one after another, each planned with the parts not yet picked).
enum class SceneOrder { kQ, kClearing };

/// What an image decoder found: the outline planned and what the answer says about the image.
struct DecodedImage {
  Polygon polygon_mm;   ///< the object's outline, mm, the image's frame: what is planned
  nlohmann::json info;  ///< null, or the answer's "image" (format, size, warnings...)
  /// > 0: the answer gives "palm_px" (palm * pixels_per_mm) in best and every alternative.
  double pixels_per_mm = 0;
  std::vector<std::string> warnings;  ///< the image's, first in the answer's "warnings"
  /// A scene (image options "objects": "all"): every part, largest first, each planned with the
  /// others as obstacles; empty for a single-part request.
  std::vector<DecodedImage> objects;
  SceneOrder order = SceneOrder::kQ;  ///< a scene's image option "order"
  /// Instead of pixels_per_mm, for a calibrated camera: the map from the plane's mm back to pixels,
  /// for "palm_px".
  std::function<Vec2(Vec2)> mm_to_px;
};

/// Image bytes -> the object's outline, or a Problem (400/413/415/422). May be called
/// concurrently.
using ImageDecoder = std::function<ApiResult<DecodedImage>(const ImageInput&)>;

/// graspd installs vision::image_decoder (grasp/vision/image.h).

/// A plan body, read: the REQUEST's fields (for an image: without "object") and the image, if any.
struct PlanBody {
  nlohmann::json request = nlohmann::json::object();
  std::optional<ImageInput> image;
};

/// An application/json body: its text parsed (parse_json_text: 400 malformed-json). An "object"
/// with "image" gives the image: the image file's bytes as RFC 4648 base64 (either alphabet,
/// padding optional) or a data: URL ("data:image/png;base64,..."; its media type becomes the
/// image's), the object's other fields its options; the request's fields are then the rest,
/// without "object". 400 invalid-request at /object/image for an image that is no base64 string,
/// at /object for a "polygon" beside it.
ApiResult<PlanBody> read_json_body(std::string_view text, const RequestLimits& limits = {});

/// One part of a multipart/form-data body, as the HTTP layer parsed it.
struct FormPart {
  std::string_view name;
  std::string_view media_type;  ///< the part's Content-Type, lower case, without parameters
  std::string_view content;
};
/// The shorthand names: the flat option names of a raw image body's query string, also taken at
/// the top of a multipart body's options part. pixels_per_mm, fit_mm, camera (in a query string
/// a JSON object's text) and objects go to the image options; from_deg, to_deg and step_deg to
/// "search"; alternatives and deadline_ms stay at the top (a multipart options part has them there
/// already).

/// A multipart body: exactly one "image" part, an optional "options" part (a JSON object: a
/// REQUEST without "object"; its "image" object and flat image names are the image options).
/// 400 for any other part, a missing or repeated image, options that are not a JSON object, an
/// "object" among them or a name given both flat and nested.
ApiResult<PlanBody> read_multipart_body(const std::vector<FormPart>& parts,
                                        const RequestLimits& limits = {});

/// A raw image body: its bytes, its media type (lower case, without parameters) and the query
/// parameters in the order the HTTP layer holds them. 400 for an unknown or repeated parameter,
/// a value that is not a number (objects: a word; camera: a JSON object), a name given both flat
/// and nested.
ApiResult<PlanBody> read_raw_image_body(
    std::string bytes, std::string media_type,
    const std::vector<std::pair<std::string, std::string>>& query);

/// Decodes an image for a request whose "object" it becomes: the decoder's answer, or its
/// problem; 422 at /object/objects for a scene when scene_allowed is false (evaluate scores poses
/// of one object), 422 at /units for "units" other than "mm" (an image is scaled by its options).
ApiResult<DecodedImage> decode_image(const ImageInput& image, const ImageDecoder& decode,
                                     const nlohmann::json& request, bool scene_allowed);

/// One part of a scene: its request (its outline, every other part appended to the obstacles
/// sent) or why it cannot be planned, and what the image says about it.
struct ScenePart {
  ApiResult<PlanRequest> request;
  DecodedImage image;  ///< without objects
};

/// What POST /v1/grasps plans, whatever the body kind.
struct PlanInput {
  PlanRequest request;                ///< a polygon's or a single image's (unused for a scene)
  std::optional<DecodedImage> image;  ///< what the image gave (its outline is request.polygon)
  std::vector<ScenePart> scene;       ///< a scene's parts, largest first; empty otherwise
  SceneOrder order = SceneOrder::kQ;  ///< a scene's order (scene.h)
};

/// A read body -> what to plan. A polygon: parse_plan_request(body.request). An image:
/// decode_image, then the fields with the outline found (parse_plan_request of fields and
/// outline); a scene: one request per part. Statuses as those functions say.
ApiResult<PlanInput> plan_input(const PlanBody& body, const ImageDecoder& decode,
                                const RequestLimits& limits = {});

/// What POST /v1/grasps/evaluate scores.
struct EvaluateInput {
  EvaluateRequest request;            ///< the polygon sent, or the image's outline
  std::optional<DecodedImage> image;  ///< what the image gave; its info is the answer's "image"
};

/// A read JSON body -> what to evaluate: parse_evaluate_request(body.request), or for an image
/// decode_image (no scene) and the fields with the outline found.
ApiResult<EvaluateInput> evaluate_input(const PlanBody& body, const ImageDecoder& decode,
                                        const RequestLimits& limits = {});

/// The answer to a plan, built once in the frame it is wanted in: a RESULT of plan_prepared
/// (canonical frame) moved by offset (translate_result), without the outline a results cache
/// keeps in "object.polygon"; for an image also "palm_px" in best and every alternative (the
/// moved palm through image->mm_to_px when set, else * image->pixels_per_mm when > 0), the image's
/// warnings before the plan's in "warnings", and "image": image->info (unless null). The caller
/// adds its own "timing_ms" (and "cache", "request_id").
nlohmann::json plan_answer(const nlohmann::json& canonical_result, Vec2 offset,
                           const DecodedImage* image = nullptr);
/// The same for a prepared plan's RESULT (offset: plan.canonical.offset), and with a "frame"
/// "pose_base" in best and every alternative (add_poses_base: the plan's outline, its
/// generator's start clearance).
nlohmann::json plan_answer(const nlohmann::json& canonical_result, const PreparedPlan& plan,
                           const DecodedImage* image = nullptr);

}  // namespace grasp::api
