// The image media type table (media_type.h).
#include "grasp/api/media_type.h"

#include <cctype>

namespace grasp::api {
namespace {

using F = ImageFormat;

// clang-format off
constexpr ImageMediaType kTypes[] = {
    {"image/png",                F::kPng,  ".png"},
    {"image/x-png",              F::kPng,  ""},
    {"image/jpeg",               F::kJpeg, ".jpg .jpeg .jpe .jfif"},
    {"image/jpg",                F::kJpeg, ""},
    {"image/pjpeg",              F::kJpeg, ""},
    {"image/bmp",                F::kBmp,  ".bmp .dib"},
    {"image/x-bmp",              F::kBmp,  ""},
    {"image/x-ms-bmp",           F::kBmp,  ""},
    {"image/tiff",               F::kTiff, ".tif .tiff"},
    {"image/x-tiff",             F::kTiff, ""},
    {"image/x-portable-anymap",  F::kPnm,  ".pnm"},
    {"image/x-portable-bitmap",  F::kPnm,  ".pbm"},
    {"image/x-portable-graymap", F::kPnm,  ".pgm"},
    {"image/x-portable-greymap", F::kPnm,  ""},
    {"image/x-portable-pixmap",  F::kPnm,  ".ppm"},
    {"image/gif",                std::nullopt, ".gif"},
    {"image/webp",               std::nullopt, ".webp"},
    {"image/svg+xml",            std::nullopt, ".svg"},
    {"image/heic",               std::nullopt, ".heic"},
    {"image/heif",               std::nullopt, ".heif"},
    {"image/avif",               std::nullopt, ".avif"},
    {"image/x-icon",             std::nullopt, ".ico"},
    {"image/vnd.microsoft.icon", std::nullopt, ""},
};
// clang-format on

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string bare_type(std::string_view type) {
  if (const auto semi = type.find(';'); semi != std::string_view::npos) type = type.substr(0, semi);
  while (!type.empty() && (type.front() == ' ' || type.front() == '\t')) type.remove_prefix(1);
  while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.remove_suffix(1);
  return lower(type);
}

const ImageMediaType* find_type(std::string_view type) {
  for (const ImageMediaType& t : kTypes) {
    if (t.type == type) return &t;
  }
  return nullptr;
}

/// Whether the space-separated list holds ext (".jpg").
bool lists_extension(std::string_view list, std::string_view ext) {
  while (!list.empty()) {
    const auto space = list.find(' ');
    if (list.substr(0, space) == ext) return true;
    if (space == std::string_view::npos) break;
    list.remove_prefix(space + 1);
  }
  return false;
}

}  // namespace

std::span<const ImageMediaType> image_media_types() {
  return kTypes;
}

DeclaredImageType classify_image_type(std::string_view content_type) {
  DeclaredImageType d;
  d.type = bare_type(content_type);
  if (d.type.empty() || d.type == "application/octet-stream") return d;
  if (const ImageMediaType* t = find_type(d.type)) {
    d.claim = t->format ? ImageClaim::kFormat : ImageClaim::kUndecodable;
    d.format = t->format;
    return d;
  }
  d.claim = d.type.starts_with("image/") ? ImageClaim::kSniff : ImageClaim::kNotImage;
  return d;
}

bool is_image_body_type(std::string_view content_type) {
  return classify_image_type(content_type).claim != ImageClaim::kNotImage;
}

std::string_view image_media_type_for_path(std::string_view path) {
  const auto slash = path.find_last_of('/');
  const std::string_view name = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const auto dot = name.rfind('.');
  if (dot == std::string_view::npos || dot == 0) return "application/octet-stream";
  const std::string ext = lower(name.substr(dot));
  for (const ImageMediaType& t : kTypes) {
    if (t.format && lists_extension(t.extensions, ext)) return t.type;
  }
  return "application/octet-stream";
}

std::string supported_image_types() {
  return "image/png, image/jpeg, image/bmp, image/tiff, image/x-portable-anymap (pbm, pgm, ppm)";
}

}  // namespace grasp::api
