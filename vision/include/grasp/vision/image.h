#pragma once
/// Images in: the object's outline extracted from a picture (OpenCV imgcodecs + imgproc), and a
/// plan from image bytes. "The contour is extracted from the image that contains the object; any
/// holes inside the object are ignored" (paper, section 4).
///
/// Image frame: origin at the top-left corner of the top-left pixel, x right, y down; pixel
/// (column c, row r) covers [c, c + 1] x [r, r + 1] in pixel units. Lengths in mm are pixel
/// units / pixels_per_mm in the same frame. Angles (approach, palm) run from +x toward +y as
/// everywhere in graspd, which in this frame is clockwise on the screen.
///
/// Statuses (RFC 9457 problems, see problem.h for the shared ones):
///
// clang-format off
///   status  type slug                when
///   415     unsupported-media-type   the bytes are not PNG, JPEG, BMP, TIFF or PNM (PBM/PGM/PPM):
///                                    GIF, WebP, random bytes, ...; or the declared Content-Type
///                                    names another format (media_type.h) or is not an image type
///   413     image-too-large          width x height (read from the header, before decoding) is
///                                    over ImageOptions::max_pixels
///   422     invalid-image            zero bytes, a truncated or corrupt file, a header that
///                                    contradicts itself or the decoded image, a zero dimension
///   422     no-object                nothing but background once specks are removed (a blank or
///                                    1 x 1 image, a threshold that keeps nothing)
///   400/422 invalid-request /        image options of the wrong type / out of range
///           invalid-argument         (pointer under "/image")
///   422     invalid-argument         a camera homography that is singular, not finite or badly
///                                    conditioned over the picture (camera.h), at
///                                    /image/camera/homography
// clang-format on
///
/// Extraction: grayscale (an alpha channel that is not fully opaque is the object mask); the
/// threshold is Otsu's unless given (light means gray > threshold); the polarity is the one whose
/// background covers most of the image border unless given; connected object components
/// (8-connected) below min_speck_px pixels are removed; the largest external contour is the object
/// (holes ignored, so a closed outline drawing gives its filled region). Warnings (not errors):
/// other objects (their areas named), the object touching the border.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grasp/api/media_type.h"
#include "grasp/api/plan_input.h"
#include "grasp/api/problem.h"
#include "grasp/api/request.h"
#include "grasp/api/scene.h"
#include "grasp/core/geometry.h"
#include "grasp/core/search.h"
#include "grasp/vision/camera.h"

namespace grasp::vision {

// The JSON contract's types this library speaks in.
using api::ApiResult;
using api::DecodedImage;
using api::ImageDecoder;
using api::ImageFormat;
using api::Problem;
using api::RequestLimits;
using api::SceneOrder;
using api::sort_by_best_q;  // the pick order of a scene's "q" order (api/scene.h)

/// "png", "jpeg", "bmp", "tiff", "pnm" (ImageFormat and the media type table: media_type.h).
const char* image_format_name(ImageFormat f);

/// Which pixels are the object.
enum class Polarity {
  kAuto,         ///< the background is the class that covers most of the image border
  kDarkOnLight,  ///< the object is dark (gray <= threshold)
  kLightOnDark,  ///< the object is light (gray > threshold)
};
/// "auto", "dark_on_light", "light_on_dark".
const char* polarity_name(Polarity p);

/// How an image becomes an object polygon. Give exactly one of pixels_per_mm, fit_mm and camera.
struct ImageOptions {
  /// Image scale, px per mm, (0, 1000].
  std::optional<double> pixels_per_mm;
  /// Or: scale so the object's longer side is this long, mm, [1, 1000]; the side of its
  /// minimum-area bounding rectangle (so a rotated copy gets the same scale).
  std::optional<double> fit_mm;
  /// Or: the camera's calibration, pixels -> the work plane's mm (camera.h), from "camera":
  /// {"homography": [[...], [...], [...]]} or {"pixels_per_mm", "origin_px", "rotation_deg"}.
  /// The outline is traced in pixels and each point mapped; the plan is in the plane's frame.
  std::optional<Homography> camera;
  Polarity polarity = Polarity::kAuto;
  std::optional<int> threshold;  ///< gray level 0..254, light means gray > threshold; Otsu if unset
  int min_speck_px = 64;         ///< object components with fewer pixels are noise, [0, 1e9]
  std::int64_t max_pixels = 16'000'000;  ///< width x height limit (413 above), [1, 2^31 - 1]
  /// "objects": "largest" (false, the default: one plan, the largest region, a warning naming
  /// the others) or "all" (true: a scene, every region above min_speck_px planned with the
  /// others as obstacles).
  bool all_objects = false;
  /// A scene's "order": "q" (the default: every part against all the others, by best Q) or
  /// "clearing" (each part planned with only the parts not yet picked); api/scene.h. Only with
  /// "objects": "all" (422 at /image/order otherwise).
  SceneOrder order = SceneOrder::kQ;
  /// 422 invalid-argument with a pointer under "/image" when a value is out of range.
  std::optional<Problem> validate() const;
};

/// Reads image options from JSON: {"pixels_per_mm" | "fit_mm" | "camera", "polarity",
/// "threshold", "min_speck_px", "max_pixels", "objects", "order"}; "camera" is {"homography": 3
/// rows of 3 numbers} (finite, not singular: 422 at .../camera/homography) or {"pixels_per_mm"
/// (0, 1000], "origin_px": [x, y] (default [0, 0]), "rotation_deg" (default 0)}. The
/// homography's conditioning over the picture (camera.h) is checked once the header gives its
/// size: 422 invalid-argument at /image/camera/homography. Strict like every request: unknown
/// fields and wrong types are 400, out-of-range values 422, pointers below `pointer`. Fields absent
/// keep the values of `defaults`; max_pixels may only lower defaults.max_pixels (the server's
/// limit).
ApiResult<ImageOptions> image_options_from_json(const nlohmann::json& j,
                                                const ImageOptions& defaults = {},
                                                const std::string& pointer = "/image");

/// What the header says, read without decoding.
struct ImageHeader {
  ImageFormat format = ImageFormat::kPng;
  int width_px = 0;
  int height_px = 0;
};

/// Sniffs the magic bytes and reads the dimensions from the header (PNG IHDR, JPEG SOF, BMP
/// info header, TIFF IFD tags 256/257, PNM header); also checks what can be checked without
/// decoding (PNG chunk structure up to IEND, JPEG EOI after the scan, BMP and binary PNM pixel
/// data present). declared_type: the Content-Type sent with the bytes, classified by the media
/// type table (media_type.h): a type naming a decoded format must match the bytes; "",
/// application/octet-stream and unlisted image/* aliases let the bytes decide.
/// Statuses as above (415, 413 for max_pixels, 422).
ApiResult<ImageHeader> read_image_header(std::string_view bytes,
                                         std::string_view declared_type = {},
                                         std::int64_t max_pixels = 16'000'000);

/// The object found in an image.
struct ImageObject {
  Polygon polygon_mm;  ///< outer contour, mm, image frame (pixel edges, not pixel centres), or
                       ///< the work plane's frame with a camera
  std::optional<Homography> camera;  ///< pixels -> mm when the options gave one
  Polygon polygon_px;                ///< the same in pixel units
  ImageHeader header;
  double pixels_per_mm = 0;  ///< the scale; with a camera its local scale at the outline's centroid
  Polarity polarity = Polarity::kAuto;  ///< the one used (never kAuto)
  int threshold = 0;                    ///< the one used
  double area_px = 0;                   ///< area of the polygon, px^2
  int specks_removed = 0;               ///< components below min_speck_px
  std::vector<std::string> warnings;    ///< other objects, border contact
};

/// Decodes the bytes and extracts the object (statuses above).
ApiResult<ImageObject> extract_object(std::string_view bytes, std::string_view declared_type,
                                      const ImageOptions& options);
/// A scene: every region above min_speck_px, largest first, each with its own outline and
/// warnings (border contact), all at one scale (pixels_per_mm, or fit_mm applied to the largest
/// region). More than max_objects regions: 422 invalid-argument at /image/objects.
ApiResult<std::vector<ImageObject>> extract_objects(std::string_view bytes,
                                                    std::string_view declared_type,
                                                    const ImageOptions& options,
                                                    std::size_t max_objects);

/// The "image" member of an image plan's RESULT: {"format", "width_px", "height_px",
/// "pixels_per_mm", "polarity", "threshold", "area_px", "specks_removed", "warnings",
/// "polygon": [[x, y], ...] (mm, image frame, the contour planned)}; with a camera also "camera":
/// {"homography": the map used (pixels -> mm, rows, h33 = 1 where it can be), "condition_number":
/// κ of the normalised matrix} and "polygon" is in the work plane's frame.
nlohmann::json image_info_json(const ImageObject& object);

/// The object as a plan input (plan_input.h): its outline, image_info_json, pixels_per_mm (so the
/// answer gives palm_px; with a camera the inverse map, mm_to_px, instead) and warnings.
DecodedImage decoded_image(const ImageObject& object);

/// Image bytes -> RESULT. options: a REQUEST without "object" and "units" plus "image":
/// {ImageOptions fields} (required: it carries the scale), e.g.
///   {"image": {"fit_mm": 60}, "search": {"step_deg": 5}}.
/// The outline found is planned as a typed request (parse_plan_request of the fields and the
/// outline, prepare_plan, plan_prepared) and answered by plan_answer: the RESULT in the image
/// frame (mm) plus
///   "image": image_info_json(object),
///   "warnings": [text, ...] (image.warnings, then the plan's own),
///   "palm_px": [x, y] in best and every alternative (pixel units, image frame),
///   "timing_ms": {"image": decode + extraction, "total" including it, "sweep"}.
/// defaults: the image options' defaults and limits (the server's max_pixels).
/// With "image": {"objects": "all"} a scene (api::plan_scene, in the image's "order"):
/// {"objects": [RESULT, ...], "warnings", "timing_ms": {"image", "total"}}, each RESULT that of
/// one region with the other regions still in place as obstacles (beside the request's own
/// "obstacles") and its own "image" (polygon, warnings). One region per exec index (each planned
/// serially), the stop predicate shared: a deadline covers the scene, and the parts planned
/// before it are answered. At most 1 + limits.max_obstacles regions.
ApiResult<nlohmann::json> plan_image(std::string_view bytes, std::string_view declared_type,
                                     const nlohmann::json& options, const Executor& exec,
                                     const StopPredicate& stop = {},
                                     const ImageOptions& defaults = {},
                                     const RequestLimits& limits = {});

/// The decoder graspd installs: image_options_from_json (pointers under "/object", max_pixels
/// the server's limit), then extract_object, or for "objects": "all" extract_objects (at most
/// max_objects parts); info is image_info_json of the object.
ImageDecoder image_decoder(std::int64_t max_pixels, std::size_t max_objects);

}  // namespace grasp::vision
