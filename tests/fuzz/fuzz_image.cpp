// Fuzz target: image decoding and contour extraction (api/image.h). The input is the image
// file; its size picks the polarity and scale (so the bytes stay a valid file for the mutator).
// read_image_header runs with every declared type, extract_object with an auto one, at most
// 2^18 pixels (the server's --max-image-pixels is larger; the code paths are the same).
// Checks beyond sanitizer reports: 4xx problems only, no escaped exception, the header agrees
// with extract_object's, the contour lies in the image, mm = px / pixels_per_mm, and the plan
// request built from it passes or fails the API validation with a 4xx (no sweep runs).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_check.h"
#include "grasp/api/service.h"
#include "grasp/vision/image.h"

namespace {

using grasp::fuzz::checked;
using grasp::fuzz::fail;

constexpr std::int64_t kMaxPixels = 1 << 18;

void check_object(const grasp::vision::ImageObject& o) {
  const auto& h = o.header;
  if (o.polygon_px.size() < 3 || o.polygon_px.size() != o.polygon_mm.size()) {
    fail("contour of " + std::to_string(o.polygon_px.size()) + " vertices");
  }
  for (std::size_t k = 0; k < o.polygon_px.size(); ++k) {
    const grasp::Vec2 p = o.polygon_px[k], m = o.polygon_mm[k];
    if (!(p.x >= 0 && p.x <= h.width_px && p.y >= 0 && p.y <= h.height_px)) {
      fail("contour vertex (" + std::to_string(p.x) + ", " + std::to_string(p.y) +
           ") outside the " + std::to_string(h.width_px) + " x " + std::to_string(h.height_px) +
           " image");
    }
    if (std::abs(m.x * o.pixels_per_mm - p.x) > 1e-6 * (1 + p.x) ||
        std::abs(m.y * o.pixels_per_mm - p.y) > 1e-6 * (1 + p.y)) {
      fail("polygon_mm is not polygon_px / pixels_per_mm");
    }
  }
  if (!(o.area_px > 0) || o.area_px > double(h.width_px) * h.height_px) {
    fail("area_px " + std::to_string(o.area_px));
  }
  if (o.polarity == grasp::vision::Polarity::kAuto || o.threshold < 0 || o.threshold > 254) {
    fail("polarity or threshold not resolved");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  grasp::fuzz::guarded("image decoding", [&] {
    static const char* kTypes[] = {
        "",           "application/octet-stream", "image/png",           "image/jpeg", "image/bmp",
        "image/tiff", "image/x-portable-anymap",  "image/gif; charset=x"};
    const grasp::vision::ImageHeader* sniffed = nullptr;
    grasp::api::ApiResult<grasp::vision::ImageHeader> first =
        grasp::vision::read_image_header(bytes, "", kMaxPixels);
    sniffed = checked(first, "read_image_header");
    for (const char* type : kTypes) {
      checked(grasp::vision::read_image_header(bytes, type, kMaxPixels), "read_image_header");
    }
    grasp::vision::ImageOptions options;
    options.max_pixels = kMaxPixels;
    options.pixels_per_mm = 1.0 + static_cast<double>(size % 8);
    options.polarity = static_cast<grasp::vision::Polarity>(size / 8 % 3);
    options.min_speck_px = size % 3 == 0 ? 0 : 16;
    const auto object = grasp::vision::extract_object(bytes, "", options);
    const grasp::vision::ImageObject* o = checked(object, "extract_object");
    if (o == nullptr) return;
    if (sniffed == nullptr || sniffed->width_px != o->header.width_px ||
        sniffed->height_px != o->header.height_px || sniffed->format != o->header.format) {
      fail("extract_object decoded an image read_image_header refused or read differently");
    }
    check_object(*o);
    grasp::fuzz::dumped(grasp::vision::image_info_json(*o), "image_info_json");
    const auto request =
        grasp::api::parse_plan_request(nlohmann::json::object(), o->polygon_mm, {});
    const grasp::api::PlanRequest* r = checked(request, "parse_plan_request of an image's contour");
    if (r != nullptr) checked(grasp::api::prepare_plan(*r), "prepare_plan of an image's contour");
  });
  return 0;
}
