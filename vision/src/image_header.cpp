// Image headers read before decoding: the format from the magic bytes, the dimensions from the
// header (PNG IHDR, JPEG SOF, BMP info header, TIFF IFD, PNM header), and what can be checked of
// the structure without decoding. Every read is bounds-checked.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "grasp/api/media_type.h"
#include "grasp/vision/image.h"
#include "image_problems.h"

namespace grasp::vision {

using namespace api;  // NOLINT(google-build-using-namespace): the contract this library implements

namespace {

using detail::invalid_image;
using detail::kMaxPixelsCeiling;
using detail::unsupported;

// ---------------------------------------------------------------- bounds-checked reads

/// The image bytes with bounds-checked fixed-width reads.
class Bytes {
 public:
  explicit Bytes(std::string_view s) : s_(s) {}
  std::size_t size() const { return s_.size(); }
  bool has(std::size_t off, std::size_t n) const {
    return off <= s_.size() && n <= s_.size() - off;
  }
  std::uint8_t u8(std::size_t off) const { return static_cast<std::uint8_t>(s_[off]); }
  std::uint32_t be16(std::size_t off) const { return (std::uint32_t{u8(off)} << 8) | u8(off + 1); }
  std::uint32_t be32(std::size_t off) const { return (be16(off) << 16) | be16(off + 2); }
  std::uint32_t le16(std::size_t off) const { return (std::uint32_t{u8(off + 1)} << 8) | u8(off); }
  std::uint32_t le32(std::size_t off) const { return (le16(off + 2) << 16) | le16(off); }
  bool starts_with(std::string_view magic) const { return s_.substr(0, magic.size()) == magic; }
  bool at(std::size_t off, std::string_view text) const {
    return has(off, text.size()) && s_.substr(off, text.size()) == text;
  }
  std::string_view view() const { return s_; }

 private:
  std::string_view s_;
};

// ---------------------------------------------------------------- formats and content types

constexpr std::string_view kPngMagic = "\x89PNG\r\n\x1a\n";

struct Sniffed {
  std::optional<ImageFormat> format;
  std::string other;  ///< a recognised but unsupported format, "" if unknown
};

Sniffed sniff(const Bytes& b) {
  if (b.starts_with(kPngMagic)) return {ImageFormat::kPng, {}};
  if (b.starts_with("\xFF\xD8\xFF")) return {ImageFormat::kJpeg, {}};
  if (b.starts_with("BM")) return {ImageFormat::kBmp, {}};
  if (b.starts_with(std::string_view("II*\0", 4)) || b.starts_with(std::string_view("MM\0*", 4))) {
    return {ImageFormat::kTiff, {}};
  }
  if (b.size() >= 3 && b.u8(0) == 'P' && b.u8(1) >= '1' && b.u8(1) <= '6' &&
      std::strchr(" \t\r\n#", static_cast<char>(b.u8(2))) != nullptr) {
    return {ImageFormat::kPnm, {}};
  }
  if (b.starts_with("GIF87a") || b.starts_with("GIF89a")) {
    return {std::nullopt, "GIF (OpenCV 4.6 cannot decode it)"};
  }
  if (b.starts_with("RIFF") && b.at(8, "WEBP")) return {std::nullopt, "WebP"};
  if (b.starts_with(std::string_view("II+\0", 4)) || b.starts_with(std::string_view("MM\0+", 4))) {
    return {std::nullopt, "BigTIFF"};
  }
  if (b.at(4, "ftyp")) return {std::nullopt, "HEIF/AVIF"};
  if (b.starts_with("%PDF")) return {std::nullopt, "PDF"};
  if (b.starts_with("<?xml") || b.starts_with("<svg")) return {std::nullopt, "SVG"};
  if (b.starts_with(std::string_view("\0\0\1\0", 4))) return {std::nullopt, "ICO"};
  return {};
}

// ---------------------------------------------------------------- headers

/// Width and height from a header, or the problem with the header.
struct Dimensions {
  std::int64_t width = 0;
  std::int64_t height = 0;
};
using DimResult = ApiResult<Dimensions>;

bool is_png_chunk_type(const Bytes& b, std::size_t off) {
  for (std::size_t k = 0; k < 4; ++k) {
    const auto c = b.u8(off + k);
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'))) return false;
  }
  return true;
}

DimResult png_dimensions(const Bytes& b) {
  // Signature (8), then IHDR: length 13, "IHDR", width, height, depth, colour type, ...
  if (!b.has(8, 8 + 13 + 4))
    return invalid_image("PNG is truncated: it ends inside the IHDR chunk");
  if (b.be32(8) != 13 || !b.at(12, "IHDR")) {
    return invalid_image("PNG is corrupt: the first chunk is not a 13-byte IHDR");
  }
  const std::uint32_t w = b.be32(16), h = b.be32(20);
  if (w == 0 || h == 0 || w > 0x7FFFFFFFu || h > 0x7FFFFFFFu) {
    return invalid_image("PNG header gives " + std::to_string(w) + " x " + std::to_string(h) +
                         " px: each side must be 1 to 2^31 - 1");
  }
  return Dimensions{w, h};
}

/// PNG chunks walked up to IEND: every length within the file, an IDAT, an IEND.
std::optional<Problem> png_structure(const Bytes& b) {
  bool idat = false;
  std::size_t off = 8;
  while (true) {
    if (!b.has(off, 8)) return invalid_image("PNG is truncated: it ends before the IEND chunk");
    const std::uint32_t len = b.be32(off);
    if (len > 0x7FFFFFFFu || !is_png_chunk_type(b, off + 4)) {
      return invalid_image("PNG is corrupt: bad chunk at byte " + std::to_string(off));
    }
    if (!b.has(off + 8, std::size_t{len} + 4)) {
      return invalid_image("PNG is truncated: chunk at byte " + std::to_string(off) + " holds " +
                           std::to_string(len) + " bytes but the file ends first");
    }
    if (b.at(off + 4, "IDAT")) idat = true;
    if (b.at(off + 4, "IEND")) break;
    off += 12 + std::size_t{len};
  }
  if (!idat) return invalid_image("PNG is corrupt: it has no IDAT (pixel data) chunk");
  return std::nullopt;
}

bool is_jpeg_sof(std::uint32_t m) {
  return m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
}

/// JPEG markers walked to the first scan (SOS); the frame header (SOF) gives the dimensions.
/// The file must hold an EOI marker after the scan start (entropy-coded data stuffs 0xFF bytes,
/// so 0xFF 0xD9 there is the end of image).
DimResult jpeg_dimensions(const Bytes& b) {
  std::optional<Dimensions> dims;
  std::size_t off = 2;
  while (true) {
    if (!b.has(off, 2)) return invalid_image("JPEG is truncated: it ends before the image data");
    if (b.u8(off) != 0xFF) {
      return invalid_image("JPEG is corrupt: no marker at byte " + std::to_string(off));
    }
    std::uint32_t m = b.u8(off + 1);
    while (m == 0xFF) {  // fill bytes
      ++off;
      if (!b.has(off, 2)) return invalid_image("JPEG is truncated: it ends in a marker");
      m = b.u8(off + 1);
    }
    off += 2;
    if (m == 0xD8 || m == 0x01 || (m >= 0xD0 && m <= 0xD7)) continue;  // no length
    if (m == 0xD9) return invalid_image("JPEG is corrupt: end of image before any image data");
    if (!b.has(off, 2)) return invalid_image("JPEG is truncated: it ends in a marker segment");
    const std::size_t len = b.be16(off);
    if (len < 2 || !b.has(off, len)) {
      return invalid_image("JPEG is truncated: a marker segment runs past the end of the file");
    }
    if (is_jpeg_sof(m)) {
      if (len < 8) return invalid_image("JPEG is corrupt: frame header too short");
      dims = Dimensions{b.be16(off + 5), b.be16(off + 3)};
    }
    if (m == 0xDA) {  // start of scan
      if (!dims) return invalid_image("JPEG is corrupt: image data before the frame header (SOF)");
      if (b.view().find("\xFF\xD9", off + len) == std::string_view::npos) {
        return invalid_image("JPEG is truncated: no end-of-image marker after the image data");
      }
      break;
    }
    off += len;
  }
  if (dims->width == 0 || dims->height == 0) {
    return invalid_image("JPEG frame header gives " + std::to_string(dims->width) + " x " +
                         std::to_string(dims->height) +
                         " px (a height set later by DNL is not supported)");
  }
  return *dims;
}

struct BmpInfo {
  Dimensions dims;
  std::uint32_t bpp = 0;
  std::uint32_t compression = 0;
  std::uint32_t data_offset = 0;
  std::uint32_t header_size = 0;
};

ApiResult<BmpInfo> bmp_info(const Bytes& b) {
  if (!b.has(0, 26)) return invalid_image("BMP is truncated: it ends inside the header");
  BmpInfo info;
  info.data_offset = b.le32(10);
  info.header_size = b.le32(14);
  if (info.header_size == 12) {  // BITMAPCOREHEADER
    info.dims = {b.le16(18), b.le16(20)};
    info.bpp = b.le16(24);
  } else if (info.header_size >= 40 && info.header_size <= 124) {
    if (!b.has(0, 14 + 40)) return invalid_image("BMP is truncated: it ends inside the header");
    const auto w = static_cast<std::int32_t>(b.le32(18));
    const auto h = static_cast<std::int32_t>(b.le32(22));
    // A negative height is a top-down bitmap.
    info.dims = {w, h == std::numeric_limits<std::int32_t>::min() ? 0 : std::abs(std::int64_t{h})};
    info.bpp = b.le16(28);
    info.compression = b.le32(30);
  } else {
    return invalid_image("BMP is corrupt: unknown info header size " +
                         std::to_string(info.header_size));
  }
  if (info.dims.width <= 0 || info.dims.height <= 0) {
    return invalid_image("BMP header gives " + std::to_string(info.dims.width) + " x " +
                         std::to_string(info.dims.height) + " px");
  }
  return info;
}

/// Uncompressed BMP: the pixel rows must all be in the file.
std::optional<Problem> bmp_structure(const Bytes& b, const BmpInfo& info) {
  if (info.data_offset < 14 + info.header_size || info.data_offset > b.size()) {
    return invalid_image("BMP is corrupt: pixel data offset " + std::to_string(info.data_offset) +
                         " lies outside the file");
  }
  const bool uncompressed = info.compression == 0 || info.compression == 3 || info.compression == 6;
  if (!uncompressed) return std::nullopt;  // RLE: the decoder checks
  static constexpr std::uint32_t kDepths[] = {1, 4, 8, 16, 24, 32};
  if (std::find(std::begin(kDepths), std::end(kDepths), info.bpp) == std::end(kDepths)) {
    return invalid_image("BMP is corrupt: " + std::to_string(info.bpp) + " bits per pixel");
  }
  const std::int64_t stride = (info.dims.width * info.bpp + 31) / 32 * 4;
  const std::int64_t need = stride * info.dims.height;
  if (need > static_cast<std::int64_t>(b.size() - info.data_offset)) {
    return invalid_image("BMP is truncated: " + std::to_string(need) +
                         " bytes of pixel rows expected, " +
                         std::to_string(b.size() - info.data_offset) + " present");
  }
  return std::nullopt;
}

/// A classic TIFF's first IFD: the width and height tags, and every strip or tile within the file.
class TiffReader {
 public:
  explicit TiffReader(const Bytes& b) : b_(b), little_(b.u8(0) == 'I') {}
  std::uint32_t u16(std::size_t off) const { return little_ ? b_.le16(off) : b_.be16(off); }
  std::uint32_t u32(std::size_t off) const { return little_ ? b_.le32(off) : b_.be32(off); }

  DimResult read() {
    if (!b_.has(0, 8)) return invalid_image("TIFF is truncated: it ends inside the header");
    const std::size_t ifd = u32(4);
    if (!b_.has(ifd, 2)) return invalid_image("TIFF is truncated: the first IFD lies past the end");
    const std::size_t n = u16(ifd);
    if (!b_.has(ifd + 2, 12 * n))
      return invalid_image("TIFF is truncated: it ends inside the first IFD");
    Dimensions d;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t e = ifd + 2 + 12 * k;
      const std::uint32_t tag = u16(e);
      if (tag == 256) d.width = scalar(e);
      if (tag == 257) d.height = scalar(e);
      if (tag == 273 || tag == 324) offsets_ = e;
      if (tag == 279 || tag == 325) counts_ = e;
    }
    if (d.width <= 0 || d.height <= 0) {
      return invalid_image(
          "TIFF is corrupt: the first IFD lacks a valid ImageWidth and ImageLength");
    }
    return d;
  }

  /// Strip (or tile) offsets + byte counts within the file.
  std::optional<Problem> check_data() const {
    if (offsets_ == 0 || counts_ == 0)
      return invalid_image("TIFF is corrupt: no strip or tile offsets");
    const std::uint32_t n = u32(offsets_ + 4);
    if (n != u32(counts_ + 4) || n == 0) {
      return invalid_image("TIFF is corrupt: strip offsets and byte counts differ in number");
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      const auto off = element(offsets_, k), count = element(counts_, k);
      if (!off || !count)
        return invalid_image("TIFF is truncated: its strip table lies past the end");
      if (!b_.has(*off, *count)) {
        return invalid_image("TIFF is truncated: strip " + std::to_string(k) +
                             " runs past the end of the file");
      }
    }
    return std::nullopt;
  }

 private:
  /// A SHORT or LONG tag of count 1; -1 otherwise.
  std::int64_t scalar(std::size_t e) const {
    if (u32(e + 4) != 1) return -1;
    const std::uint32_t type = u16(e + 2);
    if (type == 3) return u16(e + 8);
    if (type == 4) return u32(e + 8);
    return -1;
  }
  /// Element k of a SHORT or LONG array tag (inline when it fits in 4 bytes).
  std::optional<std::size_t> element(std::size_t e, std::uint32_t k) const {
    const std::uint32_t type = u16(e + 2), count = u32(e + 4);
    const std::size_t size = type == 3 ? 2 : type == 4 ? 4 : 0;
    if (size == 0) return std::nullopt;
    const std::size_t base = std::size_t{count} * size <= 4 ? e + 8 : u32(e + 8);
    const std::size_t at = base + std::size_t{k} * size;
    if (!b_.has(at, size)) return std::nullopt;
    return size == 2 ? u16(at) : u32(at);
  }

  const Bytes& b_;
  bool little_;
  std::size_t offsets_ = 0, counts_ = 0;
};

/// PNM (P1-P6): tokens separated by whitespace and comments; binary rasters must be complete.
class PnmReader {
 public:
  explicit PnmReader(const Bytes& b) : b_(b), kind_(b.u8(1) - '0') {}

  DimResult read() {
    pos_ = 2;
    const auto w = token(), h = token();
    if (!w || !h) return invalid_image("PNM header is truncated or not a number");
    maxval_ = 1;
    if (kind_ != 1 && kind_ != 4) {
      const auto m = token();
      if (!m || *m < 1 || *m > 65535) return invalid_image("PNM header: maxval must be 1 to 65535");
      maxval_ = *m;
    }
    if (*w <= 0 || *h <= 0) {
      return invalid_image("PNM header gives " + std::to_string(*w) + " x " + std::to_string(*h) +
                           " px");
    }
    dims_ = {*w, *h};
    return dims_;
  }

  /// Binary rasters (P4, P5, P6) must hold every byte after the one whitespace of the header.
  std::optional<Problem> check_data() const {
    if (kind_ < 4) return std::nullopt;
    const std::int64_t bytes_per_sample = maxval_ > 255 ? 2 : 1;
    const std::int64_t need = kind_ == 4   ? (dims_.width + 7) / 8 * dims_.height
                              : kind_ == 5 ? dims_.width * dims_.height * bytes_per_sample
                                           : 3 * dims_.width * dims_.height * bytes_per_sample;
    const auto have = static_cast<std::int64_t>(b_.size()) - static_cast<std::int64_t>(pos_) - 1;
    if (have < need) {
      return invalid_image("PNM is truncated: " + std::to_string(need) +
                           " bytes of pixels expected, " +
                           std::to_string(std::max<std::int64_t>(have, 0)) + " present");
    }
    return std::nullopt;
  }

 private:
  static bool space(std::uint8_t c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  }
  /// The next decimal token (at most 10 digits); pos_ is left on the byte after it.
  std::optional<std::int64_t> token() {
    while (b_.has(pos_, 1) && (space(b_.u8(pos_)) || b_.u8(pos_) == '#')) {
      if (b_.u8(pos_) == '#') {
        while (b_.has(pos_, 1) && b_.u8(pos_) != '\n' && b_.u8(pos_) != '\r') ++pos_;
      } else {
        ++pos_;
      }
    }
    std::int64_t v = 0;
    int digits = 0;
    while (b_.has(pos_, 1) && b_.u8(pos_) >= '0' && b_.u8(pos_) <= '9') {
      if (++digits > 10) return std::nullopt;
      v = 10 * v + (b_.u8(pos_) - '0');
      ++pos_;
    }
    if (digits == 0 || (b_.has(pos_, 1) && !space(b_.u8(pos_)) && b_.u8(pos_) != '#'))
      return std::nullopt;
    return v;
  }

  const Bytes& b_;
  int kind_;
  std::size_t pos_ = 2;
  std::int64_t maxval_ = 1;
  Dimensions dims_;
};

std::optional<Problem> check_pixels(ImageFormat f, const Dimensions& d, std::int64_t max_pixels) {
  if (d.width > kMaxPixelsCeiling || d.height > kMaxPixelsCeiling ||
      d.width * d.height > max_pixels) {
    return detail::too_large(std::string(image_format_name(f)) + " header gives " +
                             std::to_string(d.width) + " x " + std::to_string(d.height) + " px (" +
                             std::to_string(d.width * d.height) + " pixels); the limit is " +
                             std::to_string(max_pixels) + " pixels: downscale the image");
  }
  return std::nullopt;
}

/// Dimensions, the pixel limit, then the structure checks of one format.
ApiResult<ImageHeader> read_header_of(ImageFormat f, const Bytes& b, std::int64_t max_pixels) {
  auto header = [&](const Dimensions& d) {
    return ImageHeader{f, static_cast<int>(d.width), static_cast<int>(d.height)};
  };
  switch (f) {
    case ImageFormat::kPng: {
      auto d = png_dimensions(b);
      if (!d) return d.error();
      if (auto p = check_pixels(f, *d, max_pixels)) return *p;
      if (auto p = png_structure(b)) return *p;
      return header(*d);
    }
    case ImageFormat::kJpeg: {
      auto d = jpeg_dimensions(b);
      if (!d) return d.error();
      if (auto p = check_pixels(f, *d, max_pixels)) return *p;
      return header(*d);
    }
    case ImageFormat::kBmp: {
      auto info = bmp_info(b);
      if (!info) return info.error();
      if (auto p = check_pixels(f, info->dims, max_pixels)) return *p;
      if (auto p = bmp_structure(b, *info)) return *p;
      return header(info->dims);
    }
    case ImageFormat::kTiff: {
      TiffReader tiff(b);
      auto d = tiff.read();
      if (!d) return d.error();
      if (auto p = check_pixels(f, *d, max_pixels)) return *p;
      if (auto p = tiff.check_data()) return *p;
      return header(*d);
    }
    case ImageFormat::kPnm: {
      PnmReader pnm(b);
      auto d = pnm.read();
      if (!d) return d.error();
      if (auto p = check_pixels(f, *d, max_pixels)) return *p;
      if (auto p = pnm.check_data()) return *p;
      return header(*d);
    }
  }
  return invalid_image("unknown format");
}

}  // namespace

// ---------------------------------------------------------------- public

const char* image_format_name(ImageFormat f) {
  switch (f) {
    case ImageFormat::kPng:
      return "png";
    case ImageFormat::kJpeg:
      return "jpeg";
    case ImageFormat::kBmp:
      return "bmp";
    case ImageFormat::kTiff:
      return "tiff";
    case ImageFormat::kPnm:
      return "pnm";
  }
  return "?";
}

const char* polarity_name(Polarity p) {
  switch (p) {
    case Polarity::kAuto:
      return "auto";
    case Polarity::kDarkOnLight:
      return "dark_on_light";
    case Polarity::kLightOnDark:
      return "light_on_dark";
  }
  return "?";
}

ApiResult<ImageHeader> read_image_header(std::string_view bytes, std::string_view declared_type,
                                         std::int64_t max_pixels) {
  const DeclaredImageType declared = classify_image_type(declared_type);
  if (declared.claim == ImageClaim::kUndecodable) {
    return unsupported("Content-Type \"" + declared.type +
                       "\" names an image format graspd does "
                       "not decode");
  }
  if (declared.claim == ImageClaim::kNotImage) {
    return unsupported("Content-Type \"" + declared.type + "\" is not an image type");
  }
  if (bytes.empty()) return invalid_image("the image is empty (0 bytes)");
  if (bytes.size() > static_cast<std::size_t>(kMaxPixelsCeiling)) {
    return detail::too_large("the image file is over 2 GiB: downscale the image");
  }
  const Bytes b(bytes);
  const Sniffed s = sniff(b);
  if (!s.format) {
    return unsupported(s.other.empty() ? "the bytes are not an image format graspd reads"
                                       : "the image is " + s.other + ", which is not supported");
  }
  if (declared.format && *declared.format != *s.format) {
    return unsupported("Content-Type \"" + declared.type +
                       "\" does not match the bytes, which are " + image_format_name(*s.format));
  }
  return read_header_of(*s.format, b, max_pixels);
}

}  // namespace grasp::vision
