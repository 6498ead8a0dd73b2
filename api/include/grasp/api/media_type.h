#pragma once
/// Image media types: the one table of the Content-Types graspd knows for images (the header
/// reader, graspd's pre-routing checks and graspctl all read it), and what a declared type says
/// about the bytes that come with it.
///
/// A type of the table that names a format graspd decodes must match the bytes (else 415); one
/// that names a format it does not decode (image/gif, ...) is 415. No type,
/// application/octet-stream and an image/* type not in the table (an alias such as
/// image/x-citrix-jpeg) say nothing specific: the format is sniffed from the bytes, and only bytes
/// of no format graspd decodes are 415.

#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace grasp::api {

/// The image formats graspd decodes.
enum class ImageFormat { kPng, kJpeg, kBmp, kTiff, kPnm };

/// One row of the table.
struct ImageMediaType {
  std::string_view type;              ///< lower case, without parameters
  std::optional<ImageFormat> format;  ///< empty: a format graspd does not decode
  std::string_view extensions;  ///< file extensions that mean it (".jpg .jpeg"); "" for an alias
};
/// Every row: the decoded formats' types and their aliases, then known undecoded image types.
std::span<const ImageMediaType> image_media_types();

/// What a Content-Type says about image bytes.
enum class ImageClaim {
  kFormat,       ///< a type of the table with a format: the bytes must be that format
  kSniff,        ///< "", application/octet-stream or an image/* not in the table: the bytes decide
  kUndecodable,  ///< a type of the table without a format (image/gif, image/webp, ...)
  kNotImage,     ///< any other type (text/plain, application/json, ...)
};
struct DeclaredImageType {
  ImageClaim claim = ImageClaim::kSniff;
  std::optional<ImageFormat> format;  ///< for kFormat
  std::string type;                   ///< lower case, parameters and blanks dropped
};
/// Classifies a Content-Type value; parameters after ';' and case are ignored.
DeclaredImageType classify_image_type(std::string_view content_type);

/// Whether a raw request body of this Content-Type is taken as an image (any claim but kNotImage:
/// the header reader then decides from the bytes).
bool is_image_body_type(std::string_view content_type);

/// The media type of a file path's extension (case-insensitive), "application/octet-stream"
/// when the table has none: graspd then sniffs the bytes.
std::string_view image_media_type_for_path(std::string_view path);

/// The decoded formats' main types, for messages and Accept lists:
/// "image/png, image/jpeg, image/bmp, image/tiff, image/x-portable-anymap (pbm, pgm, ppm)".
std::string supported_image_types();

}  // namespace grasp::api
