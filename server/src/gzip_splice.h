#pragma once
// Private: gzip answers built from a body compressed once.
//
// A cached plan answer is the same bytes for every caller but for a short per-request tail
// (timing_ms, cache, request_id). The body without that tail is raw-deflated once and ended with a
// sync flush (byte-aligned, not final); each request appends its tail as a final stored block and
// the gzip trailer, whose CRC-32 comes from crc32_combine: one valid single-member gzip stream
// (RFC 1951/1952) for microseconds of work instead of compressing 47 KB per request.

#include <cstdint>
#include <string>
#include <string_view>

namespace grasp::server::detail {

struct DeflatedPrefix {
  std::string deflated;      ///< raw deflate blocks, sync-flushed, no final block
  std::uint32_t crc = 0;     ///< CRC-32 of the uncompressed prefix
  std::uint64_t length = 0;  ///< its length in bytes
};

/// Compresses prefix (zlib level 6). Throws std::runtime_error if zlib fails (out of memory).
DeflatedPrefix deflate_prefix(std::string_view prefix);

/// The gzip member of prefix + suffix: header, prefix.deflated, suffix as final stored block(s),
/// trailer.
std::string gzip_with_suffix(const DeflatedPrefix& prefix, std::string_view suffix);

/// True when an Accept-Encoding value accepts gzip: a "gzip", "x-gzip" or "*" coding whose
/// q-value is not 0 (RFC 9110 12.5.3). Case-insensitive.
bool accepts_gzip(std::string_view accept_encoding);

}  // namespace grasp::server::detail
