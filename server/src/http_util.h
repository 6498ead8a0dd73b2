#pragma once
// Small HTTP helpers of graspd: media types, base64, entity tags, request ids, token compare.

#include <optional>
#include <string>
#include <string_view>

#include "grasp/core/geometry.h"

namespace grasp::server::detail {

/// "Application/JSON; charset=utf-8" -> "application/json".
std::string media_type(std::string_view content_type);

/// RFC 4648 base64 (padding optional, no line breaks); nullopt when not base64. A data URL
/// prefix ("data:image/png;base64,") is accepted and its media type stored in *media.
std::optional<std::string> base64_decode(std::string_view text, std::string* media = nullptr);

/// Strong entity tag (quoted) of a result: its contour hash and the caller-frame offset. The
/// planner is deterministic, so equal tags mean byte-identical results.
std::string make_etag(const std::string& contour_hash, Vec2 offset);

/// Whether an If-None-Match header value ("*", or a list of tags, weak or strong) matches etag.
bool if_none_match(std::string_view header, const std::string& etag);

/// [A-Za-z0-9._-]{1,64}
bool valid_request_id(std::string_view id);
/// 16 random lower-case hex digits.
std::string new_request_id();

/// Compares without an early exit (the time does not depend on where they differ or on the
/// length of b): compares SHA-256 digests.
bool constant_time_equal(std::string_view a, std::string_view b);

/// UTC now, "2026-12-13T19:43:22.123Z".
std::string utc_timestamp();

}  // namespace grasp::server::detail
