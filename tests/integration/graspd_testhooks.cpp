// graspd with a test image decoder plugged into the image_decoder hook, so the integration suite
// can drive the image paths (JSON base64, raw body, multipart) and a handler exception.
//
// The "image" is text: "square:N" is an N x N pixel square (scaled by pixels_per_mm); "throw"
// throws an exception whose text must never reach a client; anything else is 422.

#include <charconv>
#include <stdexcept>
#include <string>

#include "grasp/server/server.h"

namespace {

grasp::api::ApiResult<grasp::server::DecodedImage> decode(const grasp::server::ImageInput& in) {
  using grasp::api::make_problem;
  if (in.bytes == "throw")
    throw std::runtime_error("secret-internal-detail: decoder state 0xdeadbeef");
  constexpr std::string_view kSquare = "square:";
  if (in.bytes.rfind(kSquare, 0) != 0)
    return make_problem(422, "invalid-image", "not a test image");
  int side_px = 0;
  const char* begin = in.bytes.data() + kSquare.size();
  const char* end = in.bytes.data() + in.bytes.size();
  if (std::from_chars(begin, end, side_px).ec != std::errc() || side_px <= 0) {
    return make_problem(422, "invalid-image", "bad square size");
  }
  const auto ppm = in.options.find("pixels_per_mm");
  if (ppm == in.options.end() || !ppm->is_number() || ppm->get<double>() <= 0) {
    return make_problem(422, "invalid-argument", "pixels_per_mm must be a positive number",
                        "/image/pixels_per_mm");
  }
  const double s = side_px / ppm->get<double>();
  grasp::server::DecodedImage out;
  out.polygon_mm = {{0, 0}, {s, 0}, {s, s}, {0, s}};
  out.info = {{"decoder", "test"}, {"side_px", side_px}, {"media_type", in.media_type}};
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  grasp::server::Hooks hooks;
  hooks.image_decoder = decode;
  return grasp::server::run_graspd(argc, argv, hooks);
}
