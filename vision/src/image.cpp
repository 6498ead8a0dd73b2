#include "grasp/vision/image.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "grasp/api/elapsed.h"
#include "grasp/api/json_reader.h"
#include "grasp/api/response.h"
#include "grasp/api/service.h"
#include "grasp/api/simple_polygon.h"
#include "image_problems.h"
#include "subpixel_outline.h"

namespace grasp::vision {

using namespace api;  // NOLINT(google-build-using-namespace): the contract this library implements

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

using detail::invalid_image;
using detail::kMaxPixelsCeiling;
using detail::no_object;

std::string num(double v) {
  return json(v).dump();
}

std::string fixed1(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

// ---------------------------------------------------------------- decoding

/// 8-bit samples of any depth OpenCV decodes to.
cv::Mat to_8bit(const cv::Mat& m) {
  if (m.depth() == CV_8U) return m;
  cv::Mat out;
  if (m.depth() == CV_16U) {
    m.convertTo(out, CV_8U, 1.0 / 257.0);
  } else {
    cv::normalize(m, out, 0, 255, cv::NORM_MINMAX, CV_8U);
  }
  return out;
}

/// The picture to threshold: gray levels, or the alpha channel when it is not fully opaque
/// (then the opaque part is the object: `alpha_mask` is set).
cv::Mat to_gray(const cv::Mat& decoded, bool& alpha_mask) {
  cv::Mat m = to_8bit(decoded);
  alpha_mask = false;
  if (m.channels() == 1) return m;
  if (m.channels() == 2 || m.channels() == 4) {
    cv::Mat alpha;
    cv::extractChannel(m, alpha, m.channels() - 1);
    double lo = 0, hi = 0;
    cv::minMaxLoc(alpha, &lo, &hi);
    if (lo < 255) {
      alpha_mask = true;
      return alpha;
    }
  }
  cv::Mat gray;
  if (m.channels() == 2) {
    cv::extractChannel(m, gray, 0);
  } else {
    cv::cvtColor(m, gray, m.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  }
  return gray;
}

ApiResult<cv::Mat> decode(std::string_view bytes, const ImageHeader& header) {
  static const bool quiet = [] {  // decoder failures are reported as problems, not on stderr
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    return true;
  }();
  (void)quiet;
  cv::Mat decoded;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U,
                         const_cast<char*>(bytes.data()));  // read only
    // A JPEG has no alpha: decoded straight to grey levels (libjpeg's luminance, without the
    // colour conversion and chroma upsampling a colour decode does).
    decoded = cv::imdecode(
        buffer, header.format == ImageFormat::kJpeg ? cv::IMREAD_GRAYSCALE : cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return invalid_image(std::string(image_format_name(header.format)) +
                         " could not be decoded (corrupt or truncated): " + e.err);
  }
  if (decoded.empty()) {
    return invalid_image(std::string(image_format_name(header.format)) +
                         " could not be decoded: the data is corrupt or truncated");
  }
  if (decoded.cols != header.width_px || decoded.rows != header.height_px) {
    return invalid_image("the header says " + std::to_string(header.width_px) + " x " +
                         std::to_string(header.height_px) + " px but the image decodes to " +
                         std::to_string(decoded.cols) + " x " + std::to_string(decoded.rows));
  }
  return decoded;
}

// ---------------------------------------------------------------- extraction

/// Light pixels (gray > threshold) as 255.
cv::Mat light_pixels(const cv::Mat& gray, const std::optional<int>& given, int& used) {
  cv::Mat light;
  if (given) {
    cv::threshold(gray, light, *given, 255, cv::THRESH_BINARY);
    used = *given;
  } else {
    used =
        static_cast<int>(cv::threshold(gray, light, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU));
  }
  return light;
}

/// Light pixels on the image border, and all border pixels.
std::pair<std::int64_t, std::int64_t> border_light(const cv::Mat& light) {
  std::int64_t lit = 0, all = 0;
  const int w = light.cols, h = light.rows;
  auto visit = [&](int r, int c) {
    ++all;
    if (light.at<std::uint8_t>(r, c) != 0) ++lit;
  };
  for (int c = 0; c < w; ++c) {
    visit(0, c);
    if (h > 1) visit(h - 1, c);
  }
  for (int r = 1; r + 1 < h; ++r) {
    visit(r, 0);
    if (w > 1) visit(r, w - 1);
  }
  return {lit, all};
}

/// Removes 8-connected components below min_px; returns how many were removed.
int remove_specks(cv::Mat& mask, int min_px) {
  if (min_px <= 1) return 0;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::uint8_t> keep(static_cast<std::size_t>(n), 255);
  keep[0] = 0;
  int removed = 0;
  for (int k = 1; k < n; ++k) {
    if (stats.at<int>(k, cv::CC_STAT_AREA) < min_px) {
      keep[static_cast<std::size_t>(k)] = 0;
      ++removed;
    }
  }
  if (removed == 0) return 0;
  for (int r = 0; r < mask.rows; ++r) {
    const int* lab = labels.ptr<int>(r);
    std::uint8_t* out = mask.ptr<std::uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) out[c] = keep[static_cast<std::size_t>(lab[c])];
  }
  return removed;
}

double shoelace(const Polygon& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.size(); ++k) a += cross(p[k], p[(k + 1) % p.size()]);
  return 0.5 * a;
}

Vec2 unit(Vec2 v) {
  const double n = norm(v);
  return n > 0 ? (1.0 / n) * v : Vec2{};
}

/// A contour through pixel centres (pixel indices), simplified and moved half a pixel outward
/// onto the pixel edges: a filled w x h px rectangle becomes exactly w x h. Pixel units, within
/// the image: a miter at an acute corner on the border would otherwise leave it (found by
/// tests/fuzz/fuzz_image).
Polygon region_outline(const std::vector<cv::Point>& contour, cv::Size image) {
  std::vector<cv::Point> simple;
  cv::approxPolyDP(contour, simple, 0.5, true);
  Polygon centres;
  for (const cv::Point& p : simple) centres.push_back({p.x + 0.5, p.y + 0.5});
  const double area = shoelace(centres);
  if (centres.size() < 3 || std::abs(area) < 1.0) {  // a dot or a line: its pixels' bounding box
    const cv::Rect r = cv::boundingRect(contour);
    const double x0 = r.x, y0 = r.y, x1 = r.x + r.width, y1 = r.y + r.height;
    return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  }
  const double side = area > 0 ? 1.0 : -1.0;  // outward normal = side * (e.y, -e.x)
  const std::size_t n = centres.size();
  Polygon out(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec2 prev = centres[(k + n - 1) % n], cur = centres[k], next = centres[(k + 1) % n];
    const Vec2 e1 = unit(cur - prev), e2 = unit(next - cur);
    const Vec2 n1 = side * Vec2{e1.y, -e1.x}, n2 = side * Vec2{e2.y, -e2.x};
    const Vec2 sum = n1 + n2;
    const double denom = 1.0 + dot(n1, n2);
    Vec2 miter = denom > 1e-9 ? (1.0 / denom) * sum : e1;
    if (norm(miter) > 2.0) miter = 2.0 * (norm(sum) > 1e-9 ? unit(sum) : e1);  // miter limit
    const Vec2 edge = cur + 0.5 * miter;
    out[k] = {std::clamp(edge.x, 0.0, static_cast<double>(image.width)),
              std::clamp(edge.y, 0.0, static_cast<double>(image.height))};
  }
  return out;
}

struct Region {
  Polygon outline;  ///< pixel units: the pixel outline (sub-pixel for the planned one)
  double area = 0;  ///< px^2
  cv::Rect box;     ///< of the contour's pixels
  std::vector<cv::Point> contour;  ///< pixel contour (cv::findContours)
};

std::vector<Region> regions_of(const cv::Mat& mask) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::vector<Region> out;
  for (const auto& c : contours) {
    Region r;
    r.outline = region_outline(c, mask.size());
    r.area = std::abs(shoelace(r.outline));
    r.box = cv::boundingRect(c);
    r.contour = c;
    out.push_back(std::move(r));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Region& a, const Region& b) { return a.area > b.area; });
  return out;
}

/// The longer side of the minimum-area rectangle around an outline (pixel units).
double longer_side(const Polygon& outline) {
  std::vector<cv::Point2f> pts;
  for (const Vec2& v : outline) pts.emplace_back(static_cast<float>(v.x), static_cast<float>(v.y));
  const cv::RotatedRect r = cv::minAreaRect(pts);
  return std::max(r.size.width, r.size.height);
}

std::string others_warning(const std::vector<Region>& regions, double ppm) {
  const double mm2 = 1.0 / (ppm * ppm);
  std::string w = std::to_string(regions.size()) + " objects found; planned the largest (" +
                  fixed1(regions[0].area * mm2) + " mm^2) and ignored " +
                  std::to_string(regions.size() - 1) + ": ";
  constexpr std::size_t kListed = 10;
  for (std::size_t k = 1; k < regions.size() && k <= kListed; ++k) {
    const cv::Rect& b = regions[k].box;
    w += (k > 1 ? ", " : "") + fixed1(regions[k].area * mm2) + " mm^2 at (" +
         fixed1((b.x + 0.5 * b.width) / ppm) + ", " + fixed1((b.y + 0.5 * b.height) / ppm) + ") mm";
  }
  if (regions.size() - 1 > kListed) w += ", ...";
  return w;
}

std::optional<std::string> border_warning(const cv::Rect& box, int w, int h) {
  std::string sides;
  auto add = [&](bool touch, const char* name) {
    if (touch) sides += (sides.empty() ? "" : ", ") + std::string(name);
  };
  add(box.x == 0, "left");
  add(box.y == 0, "top");
  add(box.x + box.width == w, "right");
  add(box.y + box.height == h, "bottom");
  if (sides.empty()) return std::nullopt;
  return "the object touches the image border (" + sides + "): it may be cut off";
}

/// Which pixels are the object, by the options or the border's majority.
cv::Mat object_mask(const cv::Mat& light, bool alpha_mask, Polarity wanted, Polarity& used) {
  used = wanted;
  if (used == Polarity::kAuto) {
    const auto [lit, all] = border_light(light);
    used = alpha_mask || 2 * lit <= all ? Polarity::kLightOnDark : Polarity::kDarkOnLight;
  }
  if (used == Polarity::kLightOnDark) return light.clone();
  cv::Mat mask;
  cv::bitwise_not(light, mask);
  return mask;
}

// ---------------------------------------------------------------- plan_image helpers

json xy(Vec2 p) {
  return json::array({p.x, p.y});
}

json polygon_json(const Polygon& p) {
  json out = json::array();
  for (const Vec2& v : p) out.push_back(xy(v));
  return out;
}

constexpr const char* kPolygonPointer = "/object/polygon";

/// The REQUEST fields of an image plan (everything but "image"), checked before any decoding.
ApiResult<json> request_fields_of(const json& options, const ImageOptions& defaults,
                                  const RequestLimits& limits, ImageOptions& image) {
  if (!options.is_object()) {
    return make_problem(400, "invalid-request",
                        "image plan options must be a JSON object with \"image\": {\"fit_mm\" | "
                        "\"pixels_per_mm\", ...}, got " +
                            api::detail::type_name(options));
  }
  for (const char* taken : {"object", "units"}) {
    if (options.contains(taken)) {
      return make_problem(400, "invalid-request",
                          std::string("an image plan takes the object from the image: remove /") +
                              taken + " (the scale goes in /image: pixels_per_mm or fit_mm)",
                          std::string("/") + taken);
    }
  }
  const auto it = options.find("image");
  if (it == options.end()) {
    return make_problem(
        400, "invalid-request",
        "missing required field /image: give the scale, e.g. {\"image\": {\"fit_mm\": 60}}",
        "/image");
  }
  auto parsed = image_options_from_json(*it, defaults, "/image");
  if (!parsed) return parsed.error();
  image = *parsed;
  json fields = options;
  fields.erase("image");
  // The other fields checked before any decoding, with a stand-in outline.
  auto req = parse_plan_request(fields, Polygon{{0, 0}, {1, 0}, {0, 1}}, {}, limits);
  if (!req) return req.error();
  return fields;
}

}  // namespace

// ---------------------------------------------------------------- public

std::optional<Problem> ImageOptions::validate() const {
  std::vector<FieldError> errors;
  auto bad = [&](const char* field, std::string detail) {
    errors.push_back({std::string("/image/") + field, std::move(detail), 422});
  };
  if (camera && (pixels_per_mm || fit_mm)) {
    bad("camera", "give the image scale once: camera, pixels_per_mm or fit_mm");
  } else if (!camera && pixels_per_mm.has_value() == fit_mm.has_value()) {
    bad(pixels_per_mm ? "fit_mm" : "pixels_per_mm",
        pixels_per_mm ? "give pixels_per_mm or fit_mm, not both"
                      : "give the image scale: pixels_per_mm (px per mm), fit_mm (the object's "
                        "longer side, mm) or camera (a homography from pixels to mm)");
  }
  if (camera) {
    if (auto fault = matrix_fault(*camera)) {
      bad("camera/homography", "/image/camera/homography is unusable: " + *fault);
    }
  }
  if (pixels_per_mm && !(*pixels_per_mm > 0 && *pixels_per_mm <= 1000)) {
    bad("pixels_per_mm", "/image/pixels_per_mm must be in (0, 1000], got " + num(*pixels_per_mm));
  }
  if (fit_mm && !(*fit_mm >= 1 && *fit_mm <= 1000)) {
    bad("fit_mm", "/image/fit_mm must be in [1, 1000] mm, got " + num(*fit_mm));
  }
  if (threshold && (*threshold < 0 || *threshold > 254)) {
    bad("threshold",
        "/image/threshold must be a gray level 0 to 254 (light means gray > threshold), got " +
            std::to_string(*threshold));
  }
  if (min_speck_px < 0 || min_speck_px > 1'000'000'000) {
    bad("min_speck_px",
        "/image/min_speck_px must be 0 to 1e9 pixels, got " + std::to_string(min_speck_px));
  }
  if (order != SceneOrder::kQ && !all_objects) {
    bad("order", "/image/order orders the parts of a scene: add \"objects\": \"all\" or drop it");
  }
  if (max_pixels < 1 || max_pixels > kMaxPixelsCeiling) {
    bad("max_pixels", "/image/max_pixels must be 1 to 2^31 - 1, got " + std::to_string(max_pixels));
  }
  if (errors.empty()) return std::nullopt;
  return problem_from_field_errors(std::move(errors));
}

namespace {

/// "camera": {"homography": [[3], [3], [3]]} or {"pixels_per_mm", "origin_px", "rotation_deg"}.
std::optional<Homography> camera_from_json(const api::detail::ObjectReader& r) {
  if (r.find("camera") == nullptr) return std::nullopt;
  const api::detail::ObjectReader c =
      r.object("camera", {"homography", "pixels_per_mm", "origin_px", "rotation_deg"});
  if (!c.present()) return std::nullopt;
  api::detail::Errors& errors = r.errors();
  const bool homography = c.find("homography") != nullptr;
  const bool square_on_camera = c.find("pixels_per_mm") != nullptr;
  if (homography == square_on_camera ||
      (homography && (c.find("origin_px") != nullptr || c.find("rotation_deg") != nullptr))) {
    errors.shape(r.pointer("camera"),
                 r.pointer("camera") +
                     " must be {\"homography\": [[h11, h12, h13], [h21, h22, h23], [h31, h32, "
                     "h33]]} (pixels to mm) or {\"pixels_per_mm\": p, \"origin_px\": [x, y], "
                     "\"rotation_deg\": a}");
    return std::nullopt;
  }
  if (homography) {
    const json& rows = *c.find("homography");
    const std::string ptr = c.pointer("homography");
    if (!rows.is_array() || rows.size() != 3) {
      errors.shape(ptr, ptr +
                            " must be 3 rows of 3 numbers, pixels to mm (OpenCV's "
                            "findHomography of pixel and plane points)");
      return std::nullopt;
    }
    Homography out;
    bool ok = true;
    for (std::size_t k = 0; k < 3; ++k) {
      ok = api::detail::read_numbers(rows[k], api::detail::pointer_join(ptr, k), errors,
                                     std::span<double>(out.h.data() + 3 * k, 3), "a row of 3") &&
           ok;
    }
    if (!ok) return std::nullopt;
    return out;
  }
  double ppm = 0, rotation = 0;
  std::array<double, 2> origin = {0, 0};
  bool ok = c.number("pixels_per_mm", ppm);
  if (c.find("origin_px") != nullptr) ok = c.numbers("origin_px", origin, "an [x, y] pair") && ok;
  if (c.find("rotation_deg") != nullptr) ok = c.number("rotation_deg", rotation) && ok;
  if (!ok) return std::nullopt;
  if (!(ppm > 0 && ppm <= 1000)) {
    errors.value(c.pointer("pixels_per_mm"),
                 c.pointer("pixels_per_mm") + " must be in (0, 1000], got " + num(ppm));
    return std::nullopt;
  }
  return square_on(ppm, {origin[0], origin[1]}, rotation);
}

}  // namespace

ApiResult<ImageOptions> image_options_from_json(const json& j, const ImageOptions& defaults,
                                                const std::string& pointer) {
  api::detail::Errors errors;
  const api::detail::ObjectReader r(&j, pointer, errors,
                                    {"pixels_per_mm", "fit_mm", "camera", "polarity", "threshold",
                                     "min_speck_px", "max_pixels", "objects", "order"});
  ImageOptions out = defaults;
  double v = 0;
  if (r.number("pixels_per_mm", v)) out.pixels_per_mm = v;
  if (r.number("fit_mm", v)) out.fit_mm = v;
  if (auto camera = camera_from_json(r)) out.camera = *camera;
  std::string polarity;
  if (r.choice("polarity", {"auto", "dark_on_light", "light_on_dark"}, polarity)) {
    out.polarity = polarity == "dark_on_light"   ? Polarity::kDarkOnLight
                   : polarity == "light_on_dark" ? Polarity::kLightOnDark
                                                 : Polarity::kAuto;
  }
  std::string objects;
  if (r.choice("objects", {"largest", "all"}, objects)) out.all_objects = objects == "all";
  std::string order;
  if (r.choice("order", {"q", "clearing"}, order))
    out.order = order == "clearing" ? SceneOrder::kClearing : SceneOrder::kQ;
  int t = 0;
  if (r.integer("threshold", t)) out.threshold = t;
  r.integer("min_speck_px", out.min_speck_px);
  int max_pixels = 0;
  if (r.integer("max_pixels", max_pixels)) {
    if (max_pixels > defaults.max_pixels) {
      errors.value(r.pointer("max_pixels"), r.pointer("max_pixels") +
                                                " may only lower the limit of " +
                                                std::to_string(defaults.max_pixels) +
                                                " pixels, got " + std::to_string(max_pixels));
    }
    out.max_pixels = max_pixels;
  }
  if (!errors.empty()) return errors.problem();
  if (auto p = out.validate()) {
    for (FieldError& e : p->errors) e.pointer = pointer + e.pointer.substr(std::strlen("/image"));
    if (p->pointer.rfind("/image", 0) == 0) p->pointer = pointer + p->pointer.substr(6);
    return *p;
  }
  return out;
}

namespace {

/// The mask of an image and its regions, largest first (statuses above).
struct Segmented {
  ImageObject base;  ///< header, polarity, threshold, specks_removed
  cv::Mat gray, mask;
  std::vector<Region> regions;
};

ApiResult<Segmented> segment(std::string_view bytes, std::string_view declared_type,
                             const ImageOptions& options) {
  if (auto p = options.validate()) return *p;
  auto header = read_image_header(bytes, declared_type, options.max_pixels);
  if (!header) return header.error();
  if (options.camera) {
    if (auto fault = homography_fault(*options.camera, header->width_px, header->height_px)) {
      return make_problem(422, "invalid-argument",
                          "the camera's homography is unusable for this picture: " + *fault,
                          "/image/camera/homography");
    }
  }
  auto decoded = decode(bytes, *header);
  if (!decoded) return decoded.error();
  Segmented out;
  out.base.header = *header;
  bool alpha_mask = false;
  out.gray = to_gray(*decoded, alpha_mask);
  const cv::Mat light = light_pixels(out.gray, options.threshold, out.base.threshold);
  out.mask = object_mask(light, alpha_mask, options.polarity, out.base.polarity);
  out.base.specks_removed = remove_specks(out.mask, options.min_speck_px);
  out.regions = regions_of(out.mask);
  if (out.regions.empty()) {
    return no_object(
        "no object in the " + std::to_string(header->width_px) + " x " +
        std::to_string(header->height_px) + " px image (threshold " +
        std::to_string(out.base.threshold) + ", polarity " + polarity_name(out.base.polarity) +
        (out.base.specks_removed
             ? ", " + std::to_string(out.base.specks_removed) + " specks below min_speck_px removed"
             : std::string()) +
        "): check the polarity and threshold");
  }
  return out;
}

/// An outline in pixels mapped through the camera onto the work plane (mm); sets the object's
/// camera and its local scale at the outline's centroid.
Polygon on_plane(const Homography& camera, const Polygon& px, ImageObject& object) {
  object.camera = camera;
  object.pixels_per_mm = pixels_per_mm_at(camera, area_centroid(px));
  Polygon mm;
  mm.reserve(px.size());
  for (const Vec2& v : px) mm.push_back(camera.apply(v));
  return mm;
}

/// One region's object: its sub-pixel outline (or the pixel one where that is not simple), in mm
/// at ppm (0: fit_mm on this region's outline), its border warning.
ImageObject object_of(const Segmented& seg, const Region& region, const ImageOptions& options,
                      double ppm) {
  ImageObject out = seg.base;
  const std::optional<Polygon> fine = detail::subpixel_outline(
      seg.gray, seg.mask, region.contour, out.polarity == Polarity::kLightOnDark,
      options.threshold ? std::optional<double>(*options.threshold + 0.5) : std::nullopt);
  const auto to_mm = [&](const Polygon& px) {
    if (options.camera) return on_plane(*options.camera, px, out);
    out.pixels_per_mm = ppm > 0                 ? ppm
                        : options.pixels_per_mm ? *options.pixels_per_mm
                                                : longer_side(px) / *options.fit_mm;
    Polygon mm;
    mm.reserve(px.size());
    for (const Vec2& v : px) mm.push_back((1.0 / out.pixels_per_mm) * v);
    return mm;
  };
  out.polygon_px = fine ? *fine : region.outline;
  out.polygon_mm = to_mm(out.polygon_px);
  // The planner checks the outline in mm and plans it with its coordinates rounded
  // (canonical_contour): features within a thousandth of a pixel could touch there. Such an
  // outline gives way to the pixel one.
  if (fine) {
    const auto canonical = canonical_contour(out.polygon_mm);
    if (!canonical || !api::detail::is_simple_polygon(out.polygon_mm) ||
        !api::detail::is_simple_polygon(*canonical)) {
      out.polygon_px = region.outline;
      out.polygon_mm = to_mm(out.polygon_px);
    }
  }
  out.area_px = std::abs(shoelace(out.polygon_px));
  if (auto w = border_warning(region.box, out.header.width_px, out.header.height_px))
    out.warnings.push_back(*w);
  return out;
}

}  // namespace

ApiResult<ImageObject> extract_object(std::string_view bytes, std::string_view declared_type,
                                      const ImageOptions& options) {
  auto seg = segment(bytes, declared_type, options);
  if (!seg) return seg.error();
  ImageObject out = object_of(*seg, seg->regions.front(), options, 0);
  if (seg->regions.size() > 1) {
    out.warnings.insert(out.warnings.begin(), others_warning(seg->regions, out.pixels_per_mm));
  }
  return out;
}

ApiResult<std::vector<ImageObject>> extract_objects(std::string_view bytes,
                                                    std::string_view declared_type,
                                                    const ImageOptions& options,
                                                    std::size_t max_objects) {
  auto seg = segment(bytes, declared_type, options);
  if (!seg) return seg.error();
  if (seg->regions.size() > max_objects) {
    return make_problem(422, "invalid-argument",
                        std::to_string(seg->regions.size()) +
                            " objects found in the image; a scene plans at most " +
                            std::to_string(max_objects) +
                            ": crop the image, raise /image/min_speck_px, or plan the largest "
                            "alone (\"objects\": \"largest\")",
                        "/image/objects");
  }
  std::vector<ImageObject> out;
  out.reserve(seg->regions.size());
  out.push_back(object_of(*seg, seg->regions.front(), options, 0));
  const double ppm = out.front().pixels_per_mm;
  for (std::size_t k = 1; k < seg->regions.size(); ++k)
    out.push_back(object_of(*seg, seg->regions[k], options, ppm));
  return out;
}

namespace {

json info_fields(const ImageObject& o) {
  return {{"format", image_format_name(o.header.format)},
          {"width_px", o.header.width_px},
          {"height_px", o.header.height_px},
          {"pixels_per_mm", o.pixels_per_mm},
          {"polarity", polarity_name(o.polarity)},
          {"threshold", o.threshold},
          {"area_px", o.area_px},
          {"specks_removed", o.specks_removed},
          {"warnings", o.warnings},
          {"polygon", polygon_json(o.polygon_mm)}};
}

}  // namespace

json image_info_json(const ImageObject& o) {
  json out = info_fields(o);
  if (o.camera) {
    const Vec2 centre{0.5 * o.header.width_px, 0.5 * o.header.height_px};
    const Homography h = normalised(*o.camera, centre);
    json rows = json::array();
    for (std::size_t r = 0; r < 3; ++r) {
      rows.push_back({h.h[3 * r], h.h[3 * r + 1], h.h[3 * r + 2]});
    }
    out["camera"] = {{"homography", std::move(rows)},
                     {"condition_number",
                      normalised_condition(*o.camera, o.header.width_px, o.header.height_px)}};
  }
  return out;
}

DecodedImage decoded_image(const ImageObject& object) {
  DecodedImage out;
  out.polygon_mm = object.polygon_mm;
  out.info = image_info_json(object);
  out.pixels_per_mm = object.pixels_per_mm;
  out.warnings = object.warnings;
  if (object.camera) {
    out.pixels_per_mm = 0;
    out.mm_to_px = [to_px = inverse(*object.camera)](Vec2 mm) { return to_px.apply(mm); };
  }
  return out;
}

namespace {

/// A problem with the outline found in an image: pointed at /image, with the object's size.
Problem image_problem(Problem p, const ImageObject& object) {
  if (p.pointer != kPolygonPointer) return p;
  const Box box = bounding_box(object.polygon_mm);
  p.pointer = "/image";
  p.detail += " (the object found in the image is " + fixed1(box.max.x - box.min.x) + " x " +
              fixed1(box.max.y - box.min.y) + " mm at " + num(object.pixels_per_mm) +
              " px/mm: check /image/pixels_per_mm or /image/fit_mm)";
  for (FieldError& e : p.errors) {
    if (e.pointer == kPolygonPointer) e.pointer = "/image";
  }
  return p;
}

/// The plan of an outline with the image plan's fields, in the canonical frame, and what was
/// planned.
ApiResult<json> plan_outline(const Polygon& outline, const json& fields,
                             const std::vector<Polygon>& others, const Executor& exec,
                             const StopPredicate& stop, const RequestLimits& limits,
                             PreparedPlan& prepared) {
  auto request = parse_plan_request(fields, outline, others, limits);
  if (!request) return request.error();
  auto plan = prepare_plan(*request);
  if (!plan) return plan.error();
  prepared = std::move(plan).value();
  return plan_prepared(prepared, exec, stop);
}

/// One object's RESULT in the image frame, `others` (a scene's other parts) among its obstacles.
ApiResult<json> plan_object(const ImageObject& object, const json& fields,
                            const std::vector<Polygon>& others, const Executor& exec,
                            const StopPredicate& stop, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  PreparedPlan prepared;
  auto result = plan_outline(object.polygon_mm, fields, others, exec, stop, limits, prepared);
  if (!result) return image_problem(result.error(), object);
  const DecodedImage image = decoded_image(object);
  json out = plan_answer(*result, prepared, &image);
  out["timing_ms"] = {{"total", ms_since(t0)}, {"sweep", (*result)["timing_ms"]["sweep"]}};
  return out;
}

/// A scene's regions planned by api::plan_scene, each part's plan swept serially on its worker.
ApiResult<api::SceneAnswer> plan_parts(const std::vector<ImageObject>& objects, const json& fields,
                                       SceneOrder order, const Executor& exec,
                                       const StopPredicate& stop, const RequestLimits& limits) {
  std::vector<ScenePart> parts;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    std::vector<Polygon> others;
    for (std::size_t j = 0; j < objects.size(); ++j) {
      if (j != k) others.push_back(objects[j].polygon_mm);
    }
    auto request = parse_plan_request(fields, objects[k].polygon_mm, others, limits);
    if (!request) request = image_problem(request.error(), objects[k]);
    parts.push_back({std::move(request), decoded_image(objects[k])});
  }
  auto prepared = api::prepare_scene(parts);
  if (!prepared) return prepared.error();
  return api::plan_scene(
      *prepared, order, exec, [&](std::size_t k, const PreparedPlan& plan) -> ApiResult<json> {
        const auto t0 = Clock::now();
        auto result = plan_prepared(plan, serial_executor(), stop);
        if (!result) return result.error();
        json out = plan_answer(*result, plan.canonical.offset, &parts[k].image);
        out["timing_ms"] = {{"total", ms_since(t0)}, {"sweep", (*result)["timing_ms"]["sweep"]}};
        return out;
      });
}

}  // namespace

ApiResult<json> plan_image(std::string_view bytes, std::string_view declared_type,
                           const json& options, const Executor& exec, const StopPredicate& stop,
                           const ImageOptions& defaults, const RequestLimits& limits) {
  const auto t0 = Clock::now();
  try {
    ImageOptions image;
    auto fields = request_fields_of(options, defaults, limits, image);
    if (!fields) return fields.error();
    if (!image.all_objects) {
      auto object = extract_object(bytes, declared_type, image);
      if (!object) return object.error();
      const double image_ms = ms_since(t0);
      auto planned = plan_object(*object, *fields, {}, exec, stop, limits);
      if (!planned) return planned;
      json out = std::move(planned).value();
      json& timing = out["timing_ms"];
      timing["image"] = image_ms;
      timing["total"] = ms_since(t0);
      return out;
    }
    const std::size_t sent = fields->contains("obstacles") ? (*fields)["obstacles"].size() : 0;
    const std::size_t room = limits.max_obstacles >= sent ? limits.max_obstacles - sent : 0;
    auto objects = extract_objects(bytes, declared_type, image, room + 1);
    if (!objects) return objects.error();
    const double image_ms = ms_since(t0);
    auto scene = plan_parts(*objects, *fields, image.order, exec, stop, limits);
    if (!scene) return scene.error();
    return json{{"objects", std::move(scene->objects)},
                {"warnings", std::move(scene->warnings)},
                {"timing_ms", {{"image", image_ms}, {"total", ms_since(t0)}}}};
  } catch (const std::exception& e) {
    return make_problem(500, "internal-error", std::string("internal error: ") + e.what());
  }
}

namespace {

/// A camera problem found while extracting, its pointer where the decoder's options are.
Problem under_object(Problem p) {
  constexpr std::string_view kCamera = "/image/camera";
  if (p.pointer.rfind(kCamera, 0) == 0) p.pointer = "/object" + p.pointer.substr(6);
  return p;
}

}  // namespace

ImageDecoder image_decoder(std::int64_t max_pixels, std::size_t max_objects) {
  return [max_pixels, max_objects](const ImageInput& in) -> ApiResult<DecodedImage> {
    ImageOptions defaults;
    defaults.max_pixels = max_pixels;
    const json options = in.options.is_null() ? json::object() : in.options;
    auto o = image_options_from_json(options, defaults, "/object");
    if (!o) return o.error();
    if (o->all_objects) {
      auto all = extract_objects(in.bytes, in.media_type, *o, max_objects);
      if (!all) return under_object(all.error());
      DecodedImage out = decoded_image(all->front());
      for (const ImageObject& part : *all) out.objects.push_back(decoded_image(part));
      out.order = o->order;
      return out;
    }
    auto object = extract_object(in.bytes, in.media_type, *o);
    if (!object) return under_object(object.error());
    return decoded_image(*object);
  };
}

}  // namespace grasp::vision
