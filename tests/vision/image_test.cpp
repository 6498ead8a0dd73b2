#include "grasp/vision/image.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "grasp/api/response.h"
#include "grasp/api/service.h"

namespace grasp::vision {
using namespace api;  // NOLINT(google-build-using-namespace)
namespace {

using nlohmann::json;

constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------- images drawn here

cv::Mat canvas(int w, int h, int background = 255) {
  return cv::Mat(h, w, CV_8UC1, cv::Scalar(background));
}

std::string encode(const cv::Mat& img, const std::string& ext = ".png") {
  std::vector<std::uint8_t> buf;
  EXPECT_TRUE(cv::imencode(ext, img, buf)) << ext;
  return {buf.begin(), buf.end()};
}

constexpr int kSuper = 8;  // drawing supersampling per side
constexpr int kShift = 4;  // sub-pixel bits of drawing coordinates

/// mm -> drawing coordinates on the supersampled canvas (<< kShift). Supersampled pixel (c, r)
/// is filled when its centre, (c + 0.5, r + 0.5) in graspd's frame, lies inside.
std::vector<cv::Point> drawn(const Polygon& mm, double ppm, Vec2 offset_mm) {
  std::vector<cv::Point> out;
  for (const Vec2& v : mm) {
    out.emplace_back(cvRound(((v.x + offset_mm.x) * ppm * kSuper - 0.5) * (1 << kShift)),
                     cvRound(((v.y + offset_mm.y) * ppm * kSuper - 0.5) * (1 << kShift)));
  }
  return out;
}

/// Paints a polygon (mm) with gray `value`, edges anti-aliased by area coverage: drawn with
/// cv::fillPoly 8x larger and reduced with INTER_AREA, so the edge lies where the polygon's is
/// (fillPoly's inclusive rasterisation then costs 1/8 px, not a whole pixel).
void fill(cv::Mat& img, const Polygon& mm, double ppm, int value, Vec2 offset_mm = {}) {
  cv::Mat big(img.rows * kSuper, img.cols * kSuper, CV_8UC1, cv::Scalar(0));
  const std::vector<std::vector<cv::Point>> polys = {drawn(mm, ppm, offset_mm)};
  cv::fillPoly(big, polys, cv::Scalar(255), cv::LINE_8, kShift);
  cv::Mat coverage;
  cv::resize(big, coverage, img.size(), 0, 0, cv::INTER_AREA);
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const double a = coverage.at<std::uint8_t>(r, c) / 255.0;
      auto& px = img.at<std::uint8_t>(r, c);
      px = cv::saturate_cast<std::uint8_t>((1 - a) * px + a * value);
    }
  }
}

Polygon ellipse_mm(Vec2 c, double a, double b, double rot_deg = 0, int n = 180) {
  Polygon p;
  const Vec2 cs = unit_deg(rot_deg);
  for (int k = 0; k < n; ++k) {
    const Vec2 u = unit_deg(360.0 * k / n);
    p.push_back(c + rotate({a / 2 * u.x, b / 2 * u.y}, cs));
  }
  return p;
}

Polygon rect_mm(Vec2 c, double w, double h, double rot_deg = 0) {
  const Vec2 cs = unit_deg(rot_deg);
  Polygon p;
  for (Vec2 v :
       {Vec2{-w / 2, -h / 2}, Vec2{w / 2, -h / 2}, Vec2{w / 2, h / 2}, Vec2{-w / 2, h / 2}}) {
    p.push_back(c + rotate(v, cs));
  }
  return p;
}

/// An irregular convex pentagon (no symmetry), mm.
Polygon pentagon_mm(Vec2 at) {
  Polygon p = {{0, 0}, {70, 0}, {62, 40}, {20, 55}, {-5, 30}};
  for (Vec2& v : p) v = v + at;
  return p;
}

double area(const Polygon& p) {
  return std::abs(signed_area(p));
}

ImageObject extract_ok(const std::string& bytes, const ImageOptions& o,
                       std::string_view type = {}) {
  auto r = extract_object(bytes, type, o);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : to_json(r.error()).dump(2));
  return r.ok() ? *r : ImageObject{};
}

Problem extract_problem(const std::string& bytes, const ImageOptions& o,
                        std::string_view type = {}) {
  auto r = extract_object(bytes, type, o);
  EXPECT_FALSE(r.ok());
  return r.ok() ? Problem{} : r.error();
}

std::string slug(const Problem& p) {
  return std::string(problem_slug(p));
}

ImageOptions at_ppm(double ppm) {
  ImageOptions o;
  o.pixels_per_mm = ppm;
  return o;
}

json coarse_fields(json image) {
  return {{"image", std::move(image)},
          {"search", {{"from_deg", 0}, {"to_deg", 350}, {"step_deg", 10}}}};
}

json plan_image_ok(const std::string& bytes, const json& options) {
  auto r = plan_image(bytes, "", options, serial_executor());
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : to_json(r.error()).dump(2));
  return r.ok() ? *r : json::object();
}

bool mentions(const std::vector<std::string>& warnings, const std::string& text) {
  for (const std::string& w : warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

/// A 60 mm disc, dark on light, 4 px/mm, centred at (40, 35) mm in a 320 x 280 px image.
cv::Mat disc_image(int object = 0, int background = 255) {
  cv::Mat img = canvas(320, 280, background);
  fill(img, ellipse_mm({40, 35}, 60, 60), 4, object);
  return img;
}
const double kDiscArea = kPi * 30 * 30;

// ---------------------------------------------------------------- extraction

TEST(ImageExtract, FilledDiscGivesItsOutlineInMmInTheImageFrame) {
  const ImageObject o = extract_ok(encode(disc_image()), at_ppm(4));
  EXPECT_EQ(o.header.format, ImageFormat::kPng);
  EXPECT_EQ(o.header.width_px, 320);
  EXPECT_EQ(o.header.height_px, 280);
  EXPECT_EQ(o.polarity, Polarity::kDarkOnLight);
  EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.01 * kDiscArea);
  const Vec2 c = area_centroid(o.polygon_mm);
  EXPECT_NEAR(c.x, 40, 0.05);
  EXPECT_NEAR(c.y, 35, 0.05);
  const Box b = bounding_box(o.polygon_mm);
  EXPECT_NEAR(b.max.x - b.min.x, 60, 0.3);
  EXPECT_TRUE(o.warnings.empty()) << o.warnings.front();
  EXPECT_DOUBLE_EQ(o.area_px, area(o.polygon_px));
}

TEST(ImageExtract, FilledRectangleIsExactOnPixelEdges) {
  cv::Mat img = canvas(200, 150);
  cv::rectangle(img, cv::Rect(20, 30, 120, 80), cv::Scalar(0), cv::FILLED);  // 120 x 80 px
  const ImageObject o = extract_ok(encode(img), at_ppm(2));
  const Box b = bounding_box(o.polygon_px);
  // The sub-pixel outline: straight edges on the pixel edges and the corners where they meet,
  // to a ten-thousandth of a pixel (the smoothing runs in single precision).
  EXPECT_NEAR(b.min.x, 20, 1e-4);
  EXPECT_NEAR(b.min.y, 30, 1e-4);
  EXPECT_NEAR(b.max.x, 140, 1e-4);
  EXPECT_NEAR(b.max.y, 110, 1e-4);
  EXPECT_NEAR(area(o.polygon_mm), 60.0 * 40.0, 0.01);
  EXPECT_EQ(o.polygon_mm.size(), 4u);
}

TEST(ImageExtract, OutlineDrawingGivesItsFilledRegion) {
  cv::Mat img = canvas(320, 280);
  // A closed line 2 px wide around a 60 mm disc (radius 120 px): outer edge at 121 px.
  cv::circle(img, cv::Point(160, 140), 120, cv::Scalar(0), 2, cv::LINE_AA);
  const ImageObject o = extract_ok(encode(img), at_ppm(4));
  const double expected = kPi * std::pow(121.0 / 4, 2);
  EXPECT_NEAR(area(o.polygon_mm), expected, 0.02 * expected);
  // Only the outline's pixels are dark, yet the object is the whole region.
  EXPECT_GT(area(o.polygon_mm), 0.9 * kDiscArea);
}

TEST(ImageExtract, InvertedPolarityIsDetectedFromTheBorder) {
  const ImageObject dark = extract_ok(encode(disc_image(0, 255)), at_ppm(4));
  const ImageObject light = extract_ok(encode(disc_image(255, 0)), at_ppm(4));
  EXPECT_EQ(dark.polarity, Polarity::kDarkOnLight);
  EXPECT_EQ(light.polarity, Polarity::kLightOnDark);
  EXPECT_NEAR(area(light.polygon_mm), area(dark.polygon_mm), 1e-9);
}

TEST(ImageExtract, GivenPolarityAndThresholdAreUsed) {
  // Gray 100 object on gray 160: a threshold of 130 splits them, either polarity can be forced.
  const std::string bytes = encode(disc_image(100, 160));
  ImageOptions o = at_ppm(4);
  o.threshold = 130;
  o.polarity = Polarity::kDarkOnLight;
  const ImageObject a = extract_ok(bytes, o);
  EXPECT_EQ(a.threshold, 130);
  EXPECT_NEAR(area(a.polygon_mm), kDiscArea, 0.01 * kDiscArea);
  o.polarity = Polarity::kLightOnDark;  // the background is the object now: the whole image
  const ImageObject b = extract_ok(bytes, o);
  EXPECT_NEAR(area(b.polygon_mm), 80 * 70, 1e-6);
  EXPECT_TRUE(mentions(b.warnings, "touches the image border"));
  o.threshold = 200;  // everything is dark: with light_on_dark nothing is the object
  const Problem p = extract_problem(bytes, o);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(slug(p), "no-object");
}

TEST(ImageExtract, OtsuSeparatesGrayLevels) {
  const ImageObject o = extract_ok(encode(disc_image(90, 170)), at_ppm(4));
  EXPECT_GE(o.threshold, 90);
  EXPECT_LT(o.threshold, 170);
  EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.01 * kDiscArea);
}

TEST(ImageExtract, NoiseSpecksAreRemoved) {
  cv::Mat img = disc_image();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> x(0, 319), y(0, 279);
  int drawn_specks = 0;
  for (int k = 0; k < 300; ++k) {
    const cv::Point p(x(rng), y(rng));
    const double r = std::hypot(p.x + 0.5 - 160, p.y + 0.5 - 140);
    if (r < 126) continue;  // keep the disc's own outline clean
    cv::rectangle(img, cv::Rect(p.x, p.y, 1 + k % 3, 1 + k % 3), cv::Scalar(0), cv::FILLED);
    ++drawn_specks;
  }
  // Light specks inside the object are holes: ignored as holes are.
  for (int k = 0; k < 40; ++k) img.at<std::uint8_t>(140 + k % 7, 100 + 3 * k) = 255;
  const ImageObject o = extract_ok(encode(img), at_ppm(4));
  EXPECT_GT(o.specks_removed, 100);
  EXPECT_LE(o.specks_removed, drawn_specks);
  EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.01 * kDiscArea);
  EXPECT_TRUE(o.warnings.empty()) << o.warnings.front();
}

TEST(ImageExtract, HolesAreIgnored) {
  cv::Mat img = disc_image();
  cv::circle(img, cv::Point(160, 140), 40, cv::Scalar(255), cv::FILLED);
  cv::circle(img, cv::Point(110, 120), 12, cv::Scalar(255), cv::FILLED);
  cv::rectangle(img, cv::Rect(180, 180, 30, 15), cv::Scalar(255), cv::FILLED);
  const ImageObject o = extract_ok(encode(img), at_ppm(4));
  EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.01 * kDiscArea);
  EXPECT_TRUE(o.warnings.empty()) << o.warnings.front();
}

TEST(ImageExtract, TwoObjectsPlanTheLargestAndWarnNamingTheOther) {
  cv::Mat img = canvas(400, 240);
  fill(img, rect_mm({30, 30}, 40, 30), 4, 0);     // 1200 mm^2
  fill(img, ellipse_mm({80, 30}, 20, 20), 4, 0);  // 314 mm^2, centred at (80, 30)
  const ImageObject o = extract_ok(encode(img), at_ppm(4));
  EXPECT_NEAR(area(o.polygon_mm), 1200, 3);
  ASSERT_EQ(o.warnings.size(), 1u);
  EXPECT_TRUE(mentions(o.warnings, "2 objects found")) << o.warnings[0];
  const std::string key = "ignored 1: ";
  const auto at = o.warnings[0].find(key);
  ASSERT_NE(at, std::string::npos) << o.warnings[0];
  EXPECT_NEAR(std::stod(o.warnings[0].substr(at + key.size())), kPi * 10 * 10, 0.01 * kPi * 10 * 10)
      << o.warnings[0];
  EXPECT_TRUE(mentions(o.warnings, "at (80.0, 30.0) mm")) << o.warnings[0];
}

TEST(ImageExtract, ObjectTouchingTheBorderIsWarned) {
  cv::Mat img = canvas(300, 200);
  cv::rectangle(img, cv::Rect(0, 40, 200, 100), cv::Scalar(0), cv::FILLED);
  const ImageObject o = extract_ok(encode(img), at_ppm(4));
  ASSERT_EQ(o.warnings.size(), 1u);
  EXPECT_TRUE(mentions(o.warnings, "touches the image border (left)")) << o.warnings[0];
}

// Found by tests/fuzz/fuzz_image (corpus crash-outline-outside-image.pgm): a one-pixel spur
// reaching the border makes acute outline corners whose miter pushed a vertex half a pixel
// outside the image (x = -0.5). The outline stays within [0, w] x [0, h].
TEST(ImageExtract, OutlineOfASpurAtTheBorderStaysInsideTheImage) {
  cv::Mat img = canvas(20, 16);
  cv::rectangle(img, cv::Rect(2, 2, 8, 12), cv::Scalar(0), cv::FILLED);
  cv::rectangle(img, cv::Rect(0, 4, 2, 1), cv::Scalar(0), cv::FILLED);  // the spur, 2 x 1 px
  ImageOptions o = at_ppm(1);
  o.min_speck_px = 0;
  const ImageObject obj = extract_ok(encode(img), o);
  ASSERT_GE(obj.polygon_px.size(), 3u);
  for (const Vec2& v : obj.polygon_px) {
    EXPECT_GE(v.x, 0);
    EXPECT_LE(v.x, 20);
    EXPECT_GE(v.y, 0);
    EXPECT_LE(v.y, 16);
  }
  EXPECT_TRUE(mentions(obj.warnings, "touches the image border (left)"));
}

TEST(ImageExtract, AlphaChannelIsTheMask) {
  cv::Mat img(200, 200, CV_8UC4, cv::Scalar(0, 0, 0, 0));  // transparent black
  cv::circle(img, cv::Point(100, 100), 60, cv::Scalar(0, 0, 0, 255), cv::FILLED);  // opaque black
  const ImageObject o = extract_ok(encode(img), at_ppm(2));
  EXPECT_NEAR(area(o.polygon_mm), kPi * 30 * 30, 0.02 * kPi * 30 * 30);
}

TEST(ImageExtract, FitMmScalesTheLongerSideOfTheMinimumRectangle) {
  for (double rot : {0.0, 30.0}) {
    cv::Mat img = canvas(400, 400);
    fill(img, rect_mm({50, 50}, 60, 30, rot), 4, 0);  // 240 x 120 px
    ImageOptions o;
    o.fit_mm = 90;
    const ImageObject obj = extract_ok(encode(img), o);
    EXPECT_NEAR(obj.pixels_per_mm, 240.0 / 90.0, 0.01 * 240.0 / 90.0) << rot;
    EXPECT_NEAR(area(obj.polygon_mm), 90 * 45, 0.02 * 90 * 45) << rot;
  }
}

TEST(ImageExtract, EverySupportedFormatRoundTrips) {
  const cv::Mat gray = disc_image();
  cv::Mat colour;
  cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
  struct Case {
    std::string ext;
    const cv::Mat* img;
    ImageFormat format;
    std::string type;
  };
  const std::vector<Case> cases = {
      {".png", &gray, ImageFormat::kPng, "image/png"},
      {".png", &colour, ImageFormat::kPng, "image/png"},
      {".jpg", &gray, ImageFormat::kJpeg, "image/jpeg"},
      {".jpg", &colour, ImageFormat::kJpeg, "image/jpeg"},
      {".bmp", &gray, ImageFormat::kBmp, "image/bmp"},
      {".bmp", &colour, ImageFormat::kBmp, "image/bmp"},
      {".tiff", &gray, ImageFormat::kTiff, "image/tiff"},
      {".tiff", &colour, ImageFormat::kTiff, "image/tiff"},
      {".pgm", &gray, ImageFormat::kPnm, "image/x-portable-graymap"},
      {".ppm", &colour, ImageFormat::kPnm, "image/x-portable-pixmap"},
      {".pbm", &gray, ImageFormat::kPnm, "image/x-portable-bitmap"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.ext + " " + std::to_string(c.img->channels()) + " channels");
    const std::string bytes = encode(*c.img, c.ext);
    auto header = read_image_header(bytes, c.type);
    ASSERT_TRUE(header.ok()) << to_json(header.error()).dump();
    EXPECT_EQ(header->format, c.format);
    EXPECT_EQ(header->width_px, 320);
    EXPECT_EQ(header->height_px, 280);
    const ImageObject o = extract_ok(bytes, at_ppm(4), c.type);
    EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.01 * kDiscArea);
    const Vec2 centroid = area_centroid(o.polygon_mm);
    EXPECT_NEAR(centroid.x, 40, 0.1);
    EXPECT_NEAR(centroid.y, 35, 0.1);
  }
}

TEST(ImageExtract, SixteenBitPngIsRead) {
  cv::Mat img(200, 200, CV_16UC1, cv::Scalar(60000));
  cv::circle(img, cv::Point(100, 100), 60, cv::Scalar(1000), cv::FILLED);
  const ImageObject o = extract_ok(encode(img), at_ppm(2));
  EXPECT_NEAR(area(o.polygon_mm), kPi * 30 * 30, 0.02 * kPi * 30 * 30);
}

// ---------------------------------------------------------------- bad images

/// A PNG signature and an IHDR chunk (CRC not checked before decoding), nothing else.
std::string png_header_only(std::uint32_t w, std::uint32_t h) {
  std::string s = "\x89PNG\r\n\x1a\n";
  auto be32 = [&](std::uint32_t v) {
    for (int k = 3; k >= 0; --k) s += static_cast<char>((v >> (8 * k)) & 0xFF);
  };
  be32(13);
  s += "IHDR";
  be32(w);
  be32(h);
  s += std::string("\x08\x00\x00\x00\x00", 5);  // 8-bit gray
  be32(0);                                      // CRC
  return s;
}

TEST(ImageBad, TruncatedPngIs422) {
  const std::string png = encode(disc_image());
  for (std::size_t keep : {png.size() / 2, png.size() - 13, std::size_t{40}, std::size_t{20}}) {
    const Problem p = extract_problem(png.substr(0, keep), at_ppm(4));
    EXPECT_EQ(p.status, 422) << keep;
    EXPECT_EQ(slug(p), "invalid-image") << keep;
  }
}

TEST(ImageBad, CorruptPixelDataIs422) {
  std::string png = encode(disc_image());
  const auto idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  for (std::size_t k = idat + 6; k < idat + 60; ++k) png[k] = static_cast<char>(0x5A ^ png[k]);
  const Problem p = extract_problem(png, at_ppm(4));
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(slug(p), "invalid-image");
}

TEST(ImageBad, TruncatedFilesOfEveryFormatAre422) {
  const cv::Mat img = disc_image();
  for (const char* ext : {".jpg", ".bmp", ".tiff", ".pgm"}) {
    const std::string bytes = encode(img, ext);
    const Problem p = extract_problem(bytes.substr(0, bytes.size() * 2 / 3), at_ppm(4));
    EXPECT_EQ(p.status, 422) << ext;
    EXPECT_EQ(slug(p), "invalid-image") << ext << ": " << p.detail;
  }
}

TEST(ImageBad, ZeroBytesIs422) {
  const Problem p = extract_problem("", at_ppm(4));
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(slug(p), "invalid-image");
  EXPECT_NE(p.detail.find("empty"), std::string::npos);
}

TEST(ImageBad, OneByOneImageHasNoObject) {
  for (int value : {0, 255}) {
    const Problem p = extract_problem(encode(canvas(1, 1, value)), at_ppm(4));
    EXPECT_EQ(p.status, 422);
    EXPECT_EQ(slug(p), "no-object");
  }
  const Problem blank = extract_problem(encode(canvas(300, 200)), at_ppm(4));
  EXPECT_EQ(slug(blank), "no-object");
  EXPECT_NE(blank.detail.find("no object"), std::string::npos);
}

TEST(ImageBad, HugePngHeaderIs413BeforeDecoding) {
  // The bytes hold no pixel data at all: 413 (not 422) shows the header alone was read.
  const std::string bytes = png_header_only(100000, 100000);
  const Problem p = extract_problem(bytes, at_ppm(4));
  EXPECT_EQ(p.status, 413);
  EXPECT_EQ(slug(p), "image-too-large");
  EXPECT_NE(p.detail.find("100000 x 100000"), std::string::npos) << p.detail;
  // The limit is configurable.
  ImageOptions small = at_ppm(4);
  small.max_pixels = 1000;
  EXPECT_EQ(extract_problem(encode(disc_image()), small).status, 413);
  // Under the limit the same header-only file is truncated: 422.
  EXPECT_EQ(extract_problem(png_header_only(100, 100), at_ppm(4)).status, 422);
}

TEST(ImageBad, RandomBytesAre415) {
  std::mt19937 rng(11);
  std::string bytes(4096, '\0');
  for (char& c : bytes) c = static_cast<char>(rng() & 0xFF);
  bytes[0] = 'Z';  // no magic starts with Z
  const Problem p = extract_problem(bytes, at_ppm(4));
  EXPECT_EQ(p.status, 415);
  EXPECT_EQ(slug(p), "unsupported-media-type");
  EXPECT_NE(p.detail.find("image/png"), std::string::npos)
      << "names the supported types: " << p.detail;
}

TEST(ImageBad, GifIs415) {
  const std::string gif = std::string("GIF89a") + std::string(64, '\0');
  const Problem p = extract_problem(gif, at_ppm(4));
  EXPECT_EQ(p.status, 415);
  EXPECT_NE(p.detail.find("GIF"), std::string::npos);
  EXPECT_EQ(extract_problem(encode(disc_image()), at_ppm(4), "image/gif").status, 415);
}

TEST(ImageBad, ContentTypeThatDoesNotMatchTheBytesIs415) {
  const std::string png = encode(disc_image());
  const Problem p = extract_problem(png, at_ppm(4), "image/jpeg");
  EXPECT_EQ(p.status, 415);
  EXPECT_NE(p.detail.find("does not match"), std::string::npos);
  // Parameters and case do not matter; octet-stream means unknown.
  EXPECT_TRUE(extract_object(png, "Image/PNG; charset=binary", at_ppm(4)).ok());
  EXPECT_TRUE(extract_object(png, "application/octet-stream", at_ppm(4)).ok());
}

TEST(ImageMediaTypes, AJpegLabelledByAnAliasOrNothingSpecificIsRead) {
  const std::string jpeg = encode(disc_image(), ".jpg");
  for (const char* type : {"image/jpeg", "image/jpg", "image/pjpeg", "application/octet-stream", "",
                           "image/x-citrix-jpeg", "IMAGE/JPG; charset=binary"}) {
    auto header = read_image_header(jpeg, type);
    ASSERT_TRUE(header.ok()) << type << ": " << to_json(header.error()).dump();
    EXPECT_EQ(header->format, ImageFormat::kJpeg) << type;
    const ImageObject o = extract_ok(jpeg, at_ppm(4), type);
    EXPECT_NEAR(area(o.polygon_mm), kDiscArea, 0.02 * kDiscArea) << type;
  }
}

TEST(ImageMediaTypes, BytesThatContradictASpecificTypeOrAreNoImageAre415) {
  const std::string jpeg = encode(disc_image(), ".jpg");
  for (const char* type : {"image/png", "image/tiff", "image/gif", "image/webp", "text/plain"}) {
    const Problem p = extract_problem(jpeg, at_ppm(4), type);
    EXPECT_EQ(p.status, 415) << type;
    EXPECT_EQ(slug(p), "unsupported-media-type") << type;
    EXPECT_NE(p.detail.find(type), std::string::npos) << "names the type: " << p.detail;
  }
  // An unlisted alias or octet-stream is sniffed: random bytes are still no image.
  const std::string noise = "Z" + std::string(200, '\x17');
  for (const char* type : {"image/x-foo", "application/octet-stream"}) {
    const Problem p = extract_problem(noise, at_ppm(4), type);
    EXPECT_EQ(p.status, 415) << type;
    EXPECT_NE(p.detail.find("image/png"), std::string::npos) << "lists what is read: " << p.detail;
  }
}

TEST(ImageBad, MutatedFilesGetAStatusNeverACrash) {
  // Truncations and byte flips of a valid file of every format: each answer is an object or a
  // documented 4xx (run under ASan by `make asan`).
  const cv::Mat img = disc_image();
  cv::Mat colour;
  cv::cvtColor(img, colour, cv::COLOR_GRAY2BGR);
  std::mt19937 rng(5);
  for (const std::string ext : {".png", ".jpg", ".bmp", ".tiff", ".pgm", ".ppm"}) {
    const std::string good = encode(ext == ".ppm" ? colour : img, ext);
    for (int trial = 0; trial < 60; ++trial) {
      std::string bad = good;
      if (trial % 3 == 0) {
        bad.resize(rng() % bad.size());
      } else {
        const std::size_t flips = 1 + rng() % 8;
        const std::size_t span =
            trial % 3 == 1 ? std::min<std::size_t>(bad.size(), 64) : bad.size();
        for (std::size_t k = 0; k < flips; ++k) bad[rng() % span] = static_cast<char>(rng() & 0xFF);
      }
      auto r = extract_object(bad, "", at_ppm(4));
      if (r.ok()) continue;
      const int status = r.error().status;
      EXPECT_TRUE(status == 413 || status == 415 || status == 422)
          << ext << " trial " << trial << ": " << to_json(r.error()).dump();
    }
  }
}

// ---------------------------------------------------------------- options

TEST(ImageOptionsJson, StrictAndValidated) {
  auto ok = image_options_from_json({{"fit_mm", 60},
                                     {"polarity", "light_on_dark"},
                                     {"threshold", 100},
                                     {"min_speck_px", 10},
                                     {"max_pixels", 1000000}});
  ASSERT_TRUE(ok.ok()) << to_json(ok.error()).dump();
  EXPECT_EQ(*ok->fit_mm, 60);
  EXPECT_EQ(ok->polarity, Polarity::kLightOnDark);
  EXPECT_EQ(*ok->threshold, 100);
  EXPECT_EQ(ok->min_speck_px, 10);
  EXPECT_EQ(ok->max_pixels, 1000000);

  auto unknown = image_options_from_json({{"fitmm", 60}});
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().status, 400);
  EXPECT_EQ(unknown.error().pointer, "/image/fitmm");
  EXPECT_NE(unknown.error().detail.find("did you mean \"fit_mm\""), std::string::npos);

  auto both = image_options_from_json({{"fit_mm", 60}, {"pixels_per_mm", 4}});
  ASSERT_FALSE(both.ok());
  EXPECT_EQ(both.error().status, 422);
  auto neither = image_options_from_json(json::object());
  ASSERT_FALSE(neither.ok());
  EXPECT_EQ(neither.error().status, 422);
  EXPECT_EQ(neither.error().pointer, "/image/pixels_per_mm");

  EXPECT_EQ(image_options_from_json({{"fit_mm", 60}, {"threshold", 300}}).error().pointer,
            "/image/threshold");
  EXPECT_EQ(image_options_from_json({{"fit_mm", 60}, {"polarity", "dark"}}).error().status, 400);
  EXPECT_EQ(image_options_from_json({{"pixels_per_mm", -1}}).error().status, 422);
  EXPECT_EQ(image_options_from_json({{"pixels_per_mm", "4"}}).error().status, 400);
  auto raise = image_options_from_json({{"fit_mm", 60}, {"max_pixels", 20'000'000}});
  ASSERT_FALSE(raise.ok());
  EXPECT_EQ(raise.error().pointer, "/image/max_pixels");
  EXPECT_EQ(
      image_options_from_json({{"fit_mm", 60}, {"threshold", -1}}, {}, "/opts").error().pointer,
      "/opts/threshold");
}

TEST(PlanImage, RequestShapeIsChecked) {
  const std::string png = encode(disc_image());
  auto missing = plan_image(png, "", json{{"search", {{"step_deg", 10}}}}, serial_executor());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().status, 400);
  EXPECT_EQ(missing.error().pointer, "/image");
  json with_object = coarse_fields({{"fit_mm", 60}});
  with_object["object"] = json::object();
  auto object = plan_image(png, "", with_object, serial_executor());
  ASSERT_FALSE(object.ok());
  EXPECT_EQ(object.error().pointer, "/object");
  // Other request fields are read as run_plan reads them, before the image is decoded.
  auto typo = plan_image("not an image", "", json{{"image", {{"fit_mm", 60}}}, {"serch", 1}},
                         serial_executor());
  ASSERT_FALSE(typo.ok());
  EXPECT_EQ(typo.error().status, 400);
  EXPECT_EQ(typo.error().pointer, "/serch");
  // An object the hand cannot wrap points at the image scale.
  auto big = plan_image(png, "", coarse_fields({{"pixels_per_mm", 0.5}}), serial_executor());
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(slug(big.error()), "object-too-large");
  EXPECT_EQ(big.error().pointer, "/image");
}

// ---------------------------------------------------------------- planning

TEST(PlanImage, ResultCarriesImageFieldsWarningsAndPalmInPixels) {
  const json r = plan_image_ok(encode(disc_image()), coarse_fields({{"pixels_per_mm", 4}}));
  ASSERT_TRUE(r.contains("image"));
  EXPECT_EQ(r["image"]["width_px"], 320);
  EXPECT_EQ(r["image"]["height_px"], 280);
  EXPECT_EQ(r["image"]["pixels_per_mm"], 4.0);
  EXPECT_EQ(r["image"]["format"], "png");
  EXPECT_TRUE(r["image"]["polygon"].is_array());
  EXPECT_TRUE(r["warnings"].is_array());
  EXPECT_TRUE(r["warnings"].empty());
  EXPECT_TRUE(r["timing_ms"].contains("image"));
  // Image frame: the centroid is where the disc was drawn.
  EXPECT_NEAR(r["object"]["centroid"][0].get<double>(), 40, 0.05);
  EXPECT_NEAR(r["object"]["centroid"][1].get<double>(), 35, 0.05);
  for (const json* g : {&r["best"], &r["alternatives"][0]}) {
    ASSERT_TRUE(g->contains("palm_px"));
    EXPECT_DOUBLE_EQ((*g)["palm_px"][0].get<double>(), 4 * (*g)["palm"]["x"].get<double>());
    EXPECT_DOUBLE_EQ((*g)["palm_px"][1].get<double>(), 4 * (*g)["palm"]["y"].get<double>());
  }
  EXPECT_TRUE(r["best"]["feasible"].get<bool>());
  EXPECT_GT(r["best"]["q"].get<double>(), 0.5);
}

TEST(PlanImage, TwoObjectsWarnInTheResult) {
  cv::Mat img = canvas(480, 320);
  fill(img, ellipse_mm({40, 40}, 60, 50), 4, 0);
  fill(img, rect_mm({100, 60}, 12, 12), 4, 0);
  const json r = plan_image_ok(encode(img), coarse_fields({{"pixels_per_mm", 4}}));
  ASSERT_EQ(r["warnings"].size(), 1u);
  EXPECT_NE(r["warnings"][0].get<std::string>().find("144.0 mm^2"), std::string::npos)
      << r["warnings"][0];
  EXPECT_NEAR(r["object"]["area_mm2"].get<double>(), kPi * 30 * 25, 0.01 * kPi * 30 * 25);
}

TEST(PlanImage, TranslatedCopyHasTheSameContourHash) {
  const Polygon shape = pentagon_mm({0, 0});
  const json fields = coarse_fields({{"pixels_per_mm", 4}});
  std::vector<json> results;
  for (Vec2 at : {Vec2{10, 10}, Vec2{31.25, 22.5}}) {  // a whole number of pixels apart
    cv::Mat img = canvas(480, 400);
    fill(img, shape, 4, 0, at);
    results.push_back(plan_image_ok(encode(img), fields));
  }
  const json& a = results[0];
  const json& b = results[1];
  // The dependency: contour_hash is itself translation-invariant.
  const Polygon square = {{0, 0}, {40, 0}, {40, 40}, {0, 40}};
  Polygon moved = square;
  for (Vec2& v : moved) v = v + Vec2{12.5, -7.25};
  ASSERT_EQ(contour_hash(square, PlanParams{}), contour_hash(moved, PlanParams{}));
  EXPECT_EQ(a["contour_hash"], b["contour_hash"]);
  EXPECT_EQ(a["best"]["q"], b["best"]["q"]);
  EXPECT_EQ(a["best"]["approach_deg"], b["best"]["approach_deg"]);
  EXPECT_NEAR(b["best"]["palm"]["x"].get<double>() - a["best"]["palm"]["x"].get<double>(), 21.25,
              1e-6);
  EXPECT_NEAR(b["best"]["palm"]["y"].get<double>() - a["best"]["palm"]["y"].get<double>(), 12.5,
              1e-6);
}

TEST(PlanImage, RotatedCopyPlansSimilarly) {
  // The pentagon turned by 30 degrees about its centre: Q(theta) of the copy follows Q(theta - 30).
  const Polygon shape = pentagon_mm({-30, -25});
  Polygon turned;
  for (const Vec2& v : shape) turned.push_back(rotate(v, unit_deg(30)));
  std::vector<json> results;
  for (const Polygon* p : {&shape, static_cast<const Polygon*>(&turned)}) {
    cv::Mat img = canvas(480, 480);
    fill(img, *p, 4, 0, {60, 60});
    results.push_back(plan_image_ok(encode(img), coarse_fields({{"fit_mm", 70}})));
  }
  const json& a = results[0]["curve"];
  const json& b = results[1]["curve"];
  ASSERT_EQ(a.size(), 36u);
  double diff = 0;
  for (std::size_t k = 0; k < 36; ++k)
    diff += std::abs(a[k]["q"].get<double>() - b[(k + 3) % 36]["q"].get<double>());
  EXPECT_LT(diff / 36, 0.03);
  // The best of 36 approaches sits on a narrow peak of Q(θ): the copies' peaks differ by ~0.06
  // where their curves agree within 0.03 on average.
  EXPECT_NEAR(results[0]["best"]["q"].get<double>(), results[1]["best"]["q"].get<double>(), 0.07);
  EXPECT_NEAR(results[0]["image"]["pixels_per_mm"].get<double>(),
              results[1]["image"]["pixels_per_mm"].get<double>(), 0.01);
}

double angle_gap(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360 - d);
}

TEST(PlanImage, ImageAndTracedPolygonGiveTheSameBestGrasp) {
  cv::Mat img = canvas(400, 360);
  fill(img, pentagon_mm({10, 10}), 5, 0);
  // Ranked by Q alone: this compares the Q measured from the picture and from the truth; the
  // robust score's neighbours make its argmax the more sensitive to the outline.
  const json search = {{"step_deg", 1}, {"rank", "q"}};
  const json fields = {{"image", {{"pixels_per_mm", 5}}}, {"search", search}};
  auto exec = serial_executor();
  auto from_image = plan_image(encode(img), "image/png", fields, exec);
  ASSERT_TRUE(from_image.ok()) << to_json(from_image.error()).dump(2);
  const json& ri = *from_image;
  // The polygon traced from the image, sent as a polygon request.
  json request = {{"object", {{"polygon", ri["image"]["polygon"]}}}, {"search", search}};
  auto from_polygon = run_plan(request, exec);
  ASSERT_TRUE(from_polygon.ok()) << to_json(from_polygon.error()).dump(2);
  const json& rp = *from_polygon;
  EXPECT_LE(
      angle_gap(ri["best"]["approach_deg"].get<double>(), rp["best"]["approach_deg"].get<double>()),
      1.0);
  EXPECT_NEAR(ri["best"]["q"].get<double>(), rp["best"]["q"].get<double>(), 0.02);
  EXPECT_EQ(ri["contour_hash"], rp["contour_hash"]);

  // And against the polygon the image was drawn from: the same grasp quality.
  json truth = {{"object", {{"polygon", json::array()}}}, {"search", search}};
  for (const Vec2& v : pentagon_mm({10, 10})) truth["object"]["polygon"].push_back({v.x, v.y});
  auto from_truth = run_plan(truth, exec);
  ASSERT_TRUE(from_truth.ok());
  EXPECT_NEAR(ri["best"]["q"].get<double>(), (*from_truth)["best"]["q"].get<double>(), 0.02);
  const json& ci = ri["curve"];
  const json& ct = (*from_truth)["curve"];
  double diff = 0, robust_diff = 0;
  for (std::size_t k = 0; k < ci.size(); ++k) {
    diff += std::abs(ci[k]["q"].get<double>() - ct[k]["q"].get<double>());
    robust_diff += std::abs(ci[k]["q_robust"].get<double>() - ct[k]["q_robust"].get<double>());
  }
  EXPECT_LT(diff / static_cast<double>(ci.size()), 0.02);
  EXPECT_LT(robust_diff / static_cast<double>(ci.size()), 0.02);
}

// ---------------------------------------------------------------- calibrated cameras

/// An irregular quadrilateral (no symmetry, every corner turning by 70° or more, which the
/// outline keeps sharp), mm.
Polygon quad_mm() {
  return {{10, 10}, {80, 10}, {70, 55}, {15, 60}};
}

/// A tilted camera over the plane of quad_mm(): the plane drawn square-on at 5 px/mm
/// (mm = flat px / 5), warped by `view` (flat px -> camera px, about 5.5 px/mm with a 1.2 : 1
/// foreshortening), and the homography that undoes
/// it (camera px -> mm).
struct TiltedView {
  cv::Matx33d view{1.0, 0.12, 40, -0.08, 1.12, 30, 2.4e-4, 3.2e-4, 1};
  Homography camera;  ///< camera px -> mm
  std::string png;
};

TiltedView tilted_view() {
  TiltedView out;
  constexpr double kFlatPpm = 5;
  cv::Mat flat = canvas(450, 350);
  fill(flat, quad_mm(), kFlatPpm, 0);
  cv::Mat seen;
  cv::warpPerspective(flat, seen, out.view, cv::Size(480, 400), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(255));
  // OpenCV puts pixel centres at whole coordinates, graspd at + 0.5 (image.h).
  const cv::Matx33d half(1, 0, 0.5, 0, 1, 0.5, 0, 0, 1), back(1, 0, -0.5, 0, 1, -0.5, 0, 0, 1);
  const cv::Matx33d to_mm =
      cv::Matx33d(1 / kFlatPpm, 0, 0, 0, 1 / kFlatPpm, 0, 0, 0, 1) * half * out.view.inv() * back;
  for (int i = 0; i < 9; ++i) out.camera.h[i] = to_mm.val[i];
  out.png = encode(seen);
  return out;
}

json homography_json(const Homography& h) {
  return json::array(
      {{h.h[0], h.h[1], h.h[2]}, {h.h[3], h.h[4], h.h[5]}, {h.h[6], h.h[7], h.h[8]}});
}

Polygon outline_of(const json& j) {
  Polygon p;
  for (const json& v : j) p.push_back({v[0].get<double>(), v[1].get<double>()});
  return p;
}

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 d = b - a;
  const double t = std::clamp(dot(p - a, d) / dot(d, d), 0.0, 1.0);
  return norm(p - (a + t * d));
}

double distance_to_outline(Vec2 p, const Polygon& poly) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, distance_to_segment(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

TEST(PlanImageCamera, APerspectiveViewPlansLikeThePolygonItShows) {
  const TiltedView v = tilted_view();
  const json search = {{"step_deg", 2}, {"rank", "q"}};
  auto exec = serial_executor();
  auto seen = plan_image(
      v.png, "image/png",
      {{"image", {{"camera", {{"homography", homography_json(v.camera)}}}}}, {"search", search}},
      exec);
  ASSERT_TRUE(seen.ok()) << to_json(seen.error()).dump(2);
  const json& r = *seen;
  json truth = {{"object", {{"polygon", json::array()}}}, {"search", search}};
  for (const Vec2& p : quad_mm()) truth["object"]["polygon"].push_back({p.x, p.y});
  auto own = run_plan(truth, exec);
  ASSERT_TRUE(own.ok());
  const json& t = *own;

  // The outline, mapped back into the camera's pixels, within 0.5 px of the quadrilateral's
  // (0.3 px here).
  const Homography to_px = inverse(v.camera);
  Polygon quad_px;
  for (const Vec2& p : quad_mm()) quad_px.push_back(to_px.apply(p));
  double worst = 0;
  for (const Vec2& p : outline_of(r["image"]["polygon"]))
    worst = std::max(worst, distance_to_outline(to_px.apply(p), quad_px));
  EXPECT_LT(worst, 0.5);
  EXPECT_TRUE(r["image"].contains("camera"));
  EXPECT_LT(r["image"]["camera"]["condition_number"].get<double>(), kMaxHomographyCondition);

  // The plan of the plane's outline: Q, palm and its angle as the polygon's own.
  EXPECT_NEAR(r["best"]["q"].get<double>(), t["best"]["q"].get<double>(), 0.03);
  const json& palm = r["best"]["palm"];
  const json& own_palm = t["best"]["palm"];
  EXPECT_LT(std::hypot(palm["x"].get<double>() - own_palm["x"].get<double>(),
                       palm["y"].get<double>() - own_palm["y"].get<double>()),
            1.0)
      << palm << " " << own_palm;
  EXPECT_LE(angle_gap(palm["angle_deg"].get<double>(), own_palm["angle_deg"].get<double>()), 2.0);
  // palm_px through the inverse map.
  const Vec2 px = to_px.apply({palm["x"].get<double>(), palm["y"].get<double>()});
  EXPECT_NEAR(r["best"]["palm_px"][0].get<double>(), px.x, 1e-9);
  EXPECT_NEAR(r["best"]["palm_px"][1].get<double>(), px.y, 1e-9);
}

TEST(PlanImageCamera, SquareOnCameraIsTheScaleTurnedAndMirrored) {
  // The disc at (40, 35) mm of the image frame, seen by a square-on camera whose plane origin is
  // at pixel (80, 240) and whose +x axis points up the screen (90°).
  const json r = plan_image_ok(
      encode(disc_image()),
      coarse_fields(
          {{"camera", {{"pixels_per_mm", 4}, {"origin_px", {80, 240}}, {"rotation_deg", 90}}}}));
  // Pixel (160, 140): 80 px right and 100 px up of the origin: plane (100, -80) / 4 mm.
  EXPECT_NEAR(r["object"]["centroid"][0].get<double>(), 25, 0.05);
  EXPECT_NEAR(r["object"]["centroid"][1].get<double>(), -20, 0.05);
  EXPECT_DOUBLE_EQ(r["image"]["pixels_per_mm"].get<double>(), 4);
  const Homography to_px = inverse(square_on(4, {80, 240}, 90));
  const json& palm = r["best"]["palm"];
  const Vec2 px = to_px.apply({palm["x"].get<double>(), palm["y"].get<double>()});
  EXPECT_NEAR(r["best"]["palm_px"][0].get<double>(), px.x, 1e-9);
  EXPECT_NEAR(r["best"]["palm_px"][1].get<double>(), px.y, 1e-9);
}

TEST(PlanImageCamera, UnusableCalibrationsAre422WithAPointer) {
  const std::string png = encode(disc_image());
  auto problem = [&](const json& camera, json extra = json::object()) {
    json image = {{"camera", camera}};
    image.update(extra);
    auto r = plan_image(png, "", coarse_fields(image), serial_executor());
    EXPECT_FALSE(r.ok());
    return r.ok() ? Problem{} : r.error();
  };
  const json singular = {{"homography", {{1, 2, 3}, {2, 4, 6}, {0, 0, 1}}}};
  Problem p = problem(singular);
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/image/camera/homography");
  EXPECT_NE(p.detail.find("singular"), std::string::npos) << p.detail;
  // The horizon through the 320 px wide picture.
  p = problem({{"homography", {{0.25, 0, 0}, {0, 0.25, 0}, {-1.0 / 200, 0, 1}}}});
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/image/camera/homography");
  EXPECT_NE(p.detail.find("horizon"), std::string::npos) << p.detail;
  p = problem({{"homography", {{0.25, 0, 0}, {0, 0.25 / 5000, 0}, {0, 0, 1}}}});
  EXPECT_EQ(p.status, 422);
  EXPECT_NE(p.detail.find("condition number"), std::string::npos) << p.detail;
  p = problem({{"homography", {{1, 0}, {0, 1}, {0, 0, 1}}}});
  EXPECT_EQ(p.status, 400);
  EXPECT_EQ(p.pointer, "/image/camera/homography/0");
  p = problem({{"pixels_per_mm", 4}}, {{"pixels_per_mm", 4}});
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/image/camera");
  p = problem({{"pixels_per_mm", 0}});
  EXPECT_EQ(p.status, 422);
  EXPECT_EQ(p.pointer, "/image/camera/pixels_per_mm");
  p = problem({{"pixels_per_mm", 4}, {"homography", singular["homography"]}});
  EXPECT_EQ(p.status, 400);
  // Through graspd's decoder the pointers are under /object.
  const ImageDecoder decode = image_decoder(16'000'000, 8);
  auto d =
      decode({png,
              "image/png",
              {{"camera", {{"homography", {{0.25, 0, 0}, {0, 0.25, 0}, {-1.0 / 200, 0, 1}}}}}}});
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.error().pointer, "/object/camera/homography");
}

}  // namespace
}  // namespace grasp::vision

// ---------------------------------------------------------------- scenes

namespace grasp::vision {
using namespace api;  // NOLINT(google-build-using-namespace)
namespace {

bool inside_polygon(const Polygon& poly, Vec2 p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y)) in = !in;
  }
  return in;
}

Polygon polygon_of(const json& j) {
  Polygon p;
  for (const json& v : j) p.push_back({v[0].get<double>(), v[1].get<double>()});
  return p;
}

/// Whether a point of the link's rectangle (both strips, from the GRASP's quads), sampled every
/// 0.1 mm, lies inside poly: independent of the planner's exact test.
bool link_meets(const json& link, const Polygon& poly) {
  const Polygon inner = polygon_of(link.at("inner")), outer = polygon_of(link.at("outer"));
  // inner = base, tip, tip + h n, base + h n; outer = base, tip, tip - h n, base - h n.
  const Vec2 a = outer[3], b = outer[2], c = inner[2];
  const double along = norm(b - a), across = norm(c - b);
  const int ns = static_cast<int>(std::ceil(along / 0.1)),
            nt = static_cast<int>(std::ceil(across / 0.1));
  for (int s = 0; s <= ns; ++s) {
    for (int t = 0; t <= nt; ++t) {
      const Vec2 p =
          a + (static_cast<double>(s) / ns) * (b - a) + (static_cast<double>(t) / nt) * (c - b);
      if (inside_polygon(poly, p)) return true;
    }
  }
  return false;
}

std::vector<const json*> grasps_of(const json& result) {
  std::vector<const json*> out = {&result.at("best")};
  for (const json& g : result.at("alternatives")) out.push_back(&g);
  return out;
}

/// Every part's best grasp and alternatives, where feasible, keep every link off every other part.
void expect_clear_of_neighbours(const json& scene) {
  const json& objects = scene.at("objects");
  for (std::size_t k = 0; k < objects.size(); ++k) {
    for (const json* g : grasps_of(objects[k])) {
      for (std::size_t j = 0; j < objects.size(); ++j) {
        if (j == k) continue;
        const Polygon other = polygon_of(objects[j].at("image").at("polygon"));
        for (const json& link : g->at("links")) {
          EXPECT_FALSE(link_meets(link, other))
              << "part " << k << " approach " << g->at("approach_deg") << " link "
              << link.at("name") << " overlaps part " << j;
        }
      }
    }
  }
}

TEST(PlanScene, ThreePartsTwelveMillimetresApartGiveThreeResultsInQOrderClearOfEachOther) {
  const double ppm = 4;
  cv::Mat img = canvas(4 * 230, 4 * 100);
  // Left to right: a 50 x 30 rectangle, a 44 x 34 ellipse, a 40 x 40 square turned 20 degrees;
  // 12 mm between neighbouring outlines along the row.
  fill(img, rect_mm({40, 50}, 50, 30), ppm, 0);
  fill(img, ellipse_mm({65 + 12 + 22, 50}, 44, 34), ppm, 0);
  const double half = 20 * (std::cos(20 * kPi / 180) + std::sin(20 * kPi / 180));  // 25.6
  fill(img, rect_mm({121 + 12 + half, 50}, 40, 40, 20), ppm, 0);
  const json options = {{"image", {{"pixels_per_mm", ppm}, {"objects", "all"}}},
                        {"search", {{"step_deg", 2}}}};
  auto out = plan_image(encode(img), "image/png", options, serial_executor());
  ASSERT_TRUE(out.ok()) << to_json(out.error()).dump();
  const json& objects = out->at("objects");
  ASSERT_EQ(objects.size(), 3u) << out->dump().substr(0, 400);
  for (std::size_t k = 0; k + 1 < objects.size(); ++k) {
    EXPECT_GE(objects[k]["best"]["q"].get<double>(), objects[k + 1]["best"]["q"].get<double>());
  }
  std::set<std::string> hashes;
  for (const json& r : objects) {
    EXPECT_TRUE(r["best"]["feasible"].get<bool>());
    EXPECT_EQ(r["obstacles"].size(), 2u) << "each part's neighbours are its obstacles";
    hashes.insert(r["contour_hash"].get<std::string>());
    EXPECT_FALSE(r["image"]["polygon"].empty());
  }
  EXPECT_EQ(hashes.size(), 3u);
  expect_clear_of_neighbours(*out);
  // The largest-only default is unchanged: one RESULT, warning of the other two.
  json largest = options;
  largest["image"].erase("objects");
  auto one = plan_image(encode(img), "image/png", largest, serial_executor());
  ASSERT_TRUE(one.ok());
  EXPECT_FALSE(one->contains("objects"));
  EXPECT_NE(one->at("warnings")[0].get<std::string>().find("3 objects found"), std::string::npos);
}

/// Runs body(0..n-1) on `threads` threads, each index once.
Executor threads_executor(int threads) {
  return [threads](std::size_t n, const std::function<void(std::size_t)>& body) {
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&] {
        for (std::size_t k = next++; k < n; k = next++) body(k);
      });
    }
    for (std::thread& t : pool) t.join();
  };
}

/// The scene's parts without what varies per run (timings).
json without_timing(json scene) {
  scene.erase("timing_ms");
  for (json& r : scene["objects"]) r.erase("timing_ms");
  return scene;
}

// Four parts in a row, 12 mm apart (a rectangle, an ellipse, a turned square, a rectangle on
// end): each near its neighbours. The clearing order picks one part after another, each planned
// with only the parts still in place, and says so.
TEST(PlanScene, ClearingOrderPlansEachPartWithOnlyThePartsNotYetPicked) {
  const double ppm = 3;
  cv::Mat img = canvas(static_cast<int>(ppm * 260), static_cast<int>(ppm * 100));
  fill(img, rect_mm({40, 50}, 50, 30), ppm, 0);
  fill(img, ellipse_mm({65 + 12 + 22, 50}, 44, 34), ppm, 0);
  const double half = 20 * (std::cos(20 * kPi / 180) + std::sin(20 * kPi / 180));  // 25.6
  fill(img, rect_mm({121 + 12 + half, 50}, 40, 40, 20), ppm, 0);
  fill(img, rect_mm({121 + 12 + 2 * half + 12 + 15, 50}, 30, 50), ppm, 0);
  json options = {{"image", {{"pixels_per_mm", ppm}, {"objects", "all"}}},
                  {"search", {{"step_deg", 5}}}};
  auto by_q = plan_image(encode(img), "image/png", options, threads_executor(2));
  ASSERT_TRUE(by_q.ok()) << to_json(by_q.error()).dump();
  options["image"]["order"] = "q";  // the default, spelled out: the same answer
  auto q_again = plan_image(encode(img), "image/png", options, threads_executor(2));
  ASSERT_TRUE(q_again.ok());
  EXPECT_EQ(without_timing(*q_again), without_timing(*by_q));
  options["image"]["order"] = "clearing";
  auto out = plan_image(encode(img), "image/png", options, threads_executor(2));
  ASSERT_TRUE(out.ok()) << to_json(out.error()).dump();
  auto serial = plan_image(encode(img), "image/png", options, serial_executor());
  ASSERT_TRUE(serial.ok());
  EXPECT_EQ(without_timing(*serial), without_timing(*out)) << "deterministic for 1 and 2 threads";
  const json& objects = out->at("objects");
  ASSERT_EQ(objects.size(), 4u) << out->at("warnings").dump();
  std::set<int> ids;
  std::size_t replanned = 0;  // picks planned without a neighbour picked before them
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const json& r = objects[k];
    ids.insert(r.at("part").get<int>());
    replanned += !r["assumed_gone"].empty();
    if (!r.contains("pick")) continue;
    EXPECT_EQ(r["pick"].get<std::size_t>(), k) << "picked parts come first, in pick order";
    // Its plan's obstacles: the near parts of the all-in-place plan minus those assumed gone.
    const json* same = nullptr;
    for (const json& q : by_q->at("objects"))
      if (q["image"]["polygon"] == r["image"]["polygon"]) same = &q;
    ASSERT_NE(same, nullptr);
    for (const json& p : r["assumed_gone"]) EXPECT_LT(p.get<std::size_t>(), k);
    EXPECT_EQ(r.value("obstacles", json::array()).size() + r["assumed_gone"].size(),
              same->value("obstacles", json::array()).size());
    if (k == 0) {
      EXPECT_EQ(r["contour_hash"], by_q->at("objects")[0]["contour_hash"]);
    }
    // Clear of every part still in place when it is picked.
    for (std::size_t j = k + 1; j < objects.size(); ++j) {
      const Polygon other = polygon_of(objects[j].at("image").at("polygon"));
      for (const json* g : grasps_of(r)) {
        if (!g->at("feasible").get<bool>()) continue;
        for (const json& link : g->at("links"))
          EXPECT_FALSE(link_meets(link, other)) << "pick " << k << " meets part " << j;
      }
    }
  }
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2, 3}));
  EXPECT_GE(replanned, 1u) << "the row's neighbours are near: some pick assumes one gone";
  ASSERT_TRUE(objects[0].contains("pick")) << out->dump().substr(0, 2000);
  EXPECT_TRUE(objects[0]["assumed_gone"].empty());
}

TEST(PlanScene, OrderIsCheckedWithItsPointer) {
  cv::Mat img = canvas(400, 200);
  fill(img, rect_mm({30, 25}, 40, 30), 4, 0);
  json options = {{"image", {{"pixels_per_mm", 4}, {"order", "clearing"}}}};
  auto alone = plan_image(encode(img), "image/png", options, serial_executor());
  ASSERT_FALSE(alone.ok());
  EXPECT_EQ(alone.error().status, 422);
  EXPECT_EQ(alone.error().pointer, "/image/order");
  options["image"]["objects"] = "all";
  options["image"]["order"] = "pick";
  auto bogus = plan_image(encode(img), "image/png", options, serial_executor());
  ASSERT_FALSE(bogus.ok());
  EXPECT_EQ(bogus.error().status, 400);
  EXPECT_EQ(bogus.error().pointer, "/image/order");
}

TEST(PlanScene, BadObjectsOptionAndTooManyPartsAreProblems) {
  cv::Mat img = canvas(400, 200);
  for (int k = 0; k < 4; ++k) fill(img, rect_mm({10.0 + 22 * k, 20}, 12, 12), 4, 0);
  json options = {{"image", {{"pixels_per_mm", 4}, {"objects", "bogus"}}}};
  auto bogus = plan_image(encode(img), "image/png", options, serial_executor());
  ASSERT_FALSE(bogus.ok());
  EXPECT_EQ(bogus.error().status, 400);
  EXPECT_EQ(bogus.error().pointer, "/image/objects");
  options["image"]["objects"] = "all";
  RequestLimits limits;
  limits.max_obstacles = 2;  // at most 3 parts
  auto many = plan_image(encode(img), "image/png", options, serial_executor(), {}, {}, limits);
  ASSERT_FALSE(many.ok());
  EXPECT_EQ(many.error().status, 422);
  EXPECT_EQ(many.error().pointer, "/image/objects");
  EXPECT_NE(many.error().detail.find("4 objects found"), std::string::npos);
}

TEST(PlanScene, CancelledSceneIsACancelledProblem) {
  cv::Mat img = canvas(400, 200);
  fill(img, rect_mm({30, 25}, 40, 30), 4, 0);
  fill(img, rect_mm({80, 25}, 40, 30), 4, 0);
  const json options = {{"image", {{"pixels_per_mm", 4}, {"objects", "all"}}}};
  auto out = plan_image(encode(img), "image/png", options, serial_executor(), [] { return true; });
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(problem_slug(out.error()), "cancelled");
}

}  // namespace
}  // namespace grasp::vision

namespace grasp::vision {
using namespace api;  // NOLINT(google-build-using-namespace)
namespace {

// Eight MPEG-7 silhouettes (../shared/data/mpeg7, skipped when absent), each scaled into a 45 mm
// box, in a 4 x 2 grid of 60 mm cells: planned as one scene within graspd's largest deadline
// (--max-deadline-ms, 60 s) on two threads, every part clear of the others.
TEST(PlanScene, EightMpeg7PartsPlanWithinTheDeadline) {
  const std::string folder = GRASP_SOURCE_DIR "/../shared/data/mpeg7";
  const char* names[] = {"apple-1.png",   "bat-1.png",  "Bone-1.png",   "bell-1.png",
                         "device0-1.png", "fork-1.png", "hammer-1.png", "key-1.png"};
  const double ppm = 4, cell_mm = 60, box_mm = 45;
  cv::Mat scene(static_cast<int>(2 * cell_mm * ppm), static_cast<int>(4 * cell_mm * ppm), CV_8UC1,
                cv::Scalar(0));
  int found = 0;
  for (int k = 0; k < 8; ++k) {
    cv::Mat part = cv::imread(folder + "/" + names[k], cv::IMREAD_GRAYSCALE);
    if (part.empty()) continue;
    cv::Mat bw;
    cv::threshold(part, bw, 127, 255, cv::THRESH_BINARY);
    const cv::Rect r = cv::boundingRect(bw);
    const double s = box_mm * ppm / std::max(r.width, r.height);
    cv::Mat small;
    cv::resize(bw(r), small, cv::Size(), s, s, cv::INTER_AREA);
    const int x = static_cast<int>(((k % 4) + 0.5) * cell_mm * ppm) - small.cols / 2;
    const int y = static_cast<int>(((k / 4) + 0.5) * cell_mm * ppm) - small.rows / 2;
    small.copyTo(scene(cv::Rect(x, y, small.cols, small.rows)));
    ++found;
  }
  if (found < 8) GTEST_SKIP() << "MPEG-7 silhouettes not found under " << folder;
  const json options = {{"image", {{"pixels_per_mm", ppm}, {"objects", "all"}}}};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  const auto t0 = std::chrono::steady_clock::now();
  auto out = plan_image(encode(scene), "image/png", options, threads_executor(2),
                        [&] { return std::chrono::steady_clock::now() >= deadline; });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(out.ok()) << to_json(out.error()).dump() << " after " << s << " s";
  ASSERT_EQ(out->at("objects").size(), 8u) << out->at("warnings").dump();
  std::cout << "[ scene    ] 8 MPEG-7 parts in " << s << " s\n";
  int feasible = 0;
  for (const json& r : out->at("objects")) feasible += r["best"]["feasible"].get<bool>();
  EXPECT_EQ(feasible, 8);
  expect_clear_of_neighbours(*out);
}

}  // namespace
}  // namespace grasp::vision
