#pragma once
// Internal: the problems of image input (statuses in grasp/vision/image.h), shared by the header
// reader and the decoder. Titles come from the problem catalogue (problem.h).

#include <cstdint>
#include <string>
#include <string_view>

#include "grasp/api/problem.h"
#include "grasp/vision/image.h"

namespace grasp::vision::detail {

/// 415: not a format graspd reads, naming the ones it does.
inline Problem unsupported(std::string detail) {
  return api::make_problem(415, "unsupported-media-type",
                           std::move(detail) + "; send one of " + api::supported_image_types());
}

/// 422: truncated, corrupt or self-contradictory image data.
inline Problem invalid_image(std::string detail) {
  return api::make_problem(422, "invalid-image", std::move(detail));
}

/// 422: nothing but background.
inline Problem no_object(std::string detail) {
  return api::make_problem(422, "no-object", std::move(detail));
}

/// 413: over the pixel limit.
inline Problem too_large(std::string detail) {
  return api::make_problem(413, "image-too-large", std::move(detail));
}

/// Width x height ceiling of any image: 2^31 - 1 pixels.
inline constexpr std::int64_t kMaxPixelsCeiling = 0x7FFFFFFF;

}  // namespace grasp::vision::detail
