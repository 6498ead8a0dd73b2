#include "gzip_splice.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace grasp::server::detail {

DeflatedPrefix deflate_prefix(std::string_view prefix) {
  DeflatedPrefix out;
  out.length = prefix.size();
  out.crc = static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0),
                                             reinterpret_cast<const Bytef*>(prefix.data()),
                                             static_cast<uInt>(prefix.size())));
  z_stream z{};
  // Raw deflate (negative window bits): the gzip header and trailer are written by hand.
  if (deflateInit2(&z, 6, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("zlib: deflateInit2 failed");
  }
  out.deflated.resize(deflateBound(&z, static_cast<uLong>(prefix.size())) + 16);
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(prefix.data()));
  z.avail_in = static_cast<uInt>(prefix.size());
  z.next_out = reinterpret_cast<Bytef*>(out.deflated.data());
  z.avail_out = static_cast<uInt>(out.deflated.size());
  const int rc = deflate(&z, Z_SYNC_FLUSH);
  const bool ok = rc == Z_OK && z.avail_in == 0 && z.avail_out > 0;
  out.deflated.resize(out.deflated.size() - z.avail_out);
  deflateEnd(&z);
  if (!ok) throw std::runtime_error("zlib: deflate failed");
  return out;
}

namespace {

void put_le32(std::string& s, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) s.push_back(static_cast<char>((v >> (8 * k)) & 0xFFu));
}

}  // namespace

std::string gzip_with_suffix(const DeflatedPrefix& prefix, std::string_view suffix) {
  std::string out;
  out.reserve(10 + prefix.deflated.size() + suffix.size() + 5 * (suffix.size() / 65535 + 1) + 8);
  // Header: magic, deflate, no flags, no mtime, no extra flags, OS unknown (255).
  out.append("\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\xff", 10);
  out += prefix.deflated;
  // Stored blocks of at most 65535 bytes; the last one final. The sync flush left the stream
  // byte-aligned, so each block header is one byte (BFINAL, BTYPE 00) then LEN and NLEN.
  std::size_t at = 0;
  do {
    const std::size_t n = std::min<std::size_t>(65535, suffix.size() - at);
    const bool last = at + n == suffix.size();
    out.push_back(last ? '\x01' : '\x00');
    const auto len = static_cast<std::uint16_t>(n);
    const auto nlen = static_cast<std::uint16_t>(~len);
    out.push_back(static_cast<char>(len & 0xFFu));
    out.push_back(static_cast<char>(len >> 8));
    out.push_back(static_cast<char>(nlen & 0xFFu));
    out.push_back(static_cast<char>(nlen >> 8));
    out.append(suffix.data() + at, n);
    at += n;
  } while (at < suffix.size());
  const uLong suffix_crc =
      crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(suffix.data()),
            static_cast<uInt>(suffix.size()));
  put_le32(out, static_cast<std::uint32_t>(
                    crc32_combine(prefix.crc, suffix_crc, static_cast<z_off_t>(suffix.size()))));
  put_le32(out, static_cast<std::uint32_t>((prefix.length + suffix.size()) & 0xFFFFFFFFu));
  return out;
}

bool accepts_gzip(std::string_view header) {
  auto trim = [](std::string_view v) {
    while (!v.empty() && (v.front() == ' ' || v.front() == '\t')) v.remove_prefix(1);
    while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.remove_suffix(1);
    return v;
  };
  // An explicit gzip (or x-gzip) decides; otherwise "*" does.
  int gzip = -1, star = -1;  // -1 absent, 0 refused (q=0), 1 accepted
  std::size_t pos = 0;
  while (pos <= header.size()) {
    std::size_t end = header.find(',', pos);
    if (end == std::string_view::npos) end = header.size();
    const std::string_view item = header.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t semi = item.find(';');
    std::string coding(trim(item.substr(0, semi)));
    std::transform(coding.begin(), coding.end(), coding.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    int* slot = coding == "gzip" || coding == "x-gzip" ? &gzip : coding == "*" ? &star : nullptr;
    if (slot == nullptr) continue;
    bool zero = false;
    std::string_view params = semi == std::string_view::npos ? "" : item.substr(semi + 1);
    while (!params.empty()) {
      const std::size_t next = params.find(';');
      const std::string_view p = trim(params.substr(0, next));
      if (p.size() >= 2 && (p[0] == 'q' || p[0] == 'Q') && p[1] == '=') {
        const std::string_view v = p.substr(2);
        // q=0, q=0.0, q=0.00, q=0.000 refuse the coding.
        zero = !v.empty() && v[0] == '0' && v.find_first_not_of("0.") == std::string_view::npos;
      }
      if (next == std::string_view::npos) break;
      params.remove_prefix(next + 1);
    }
    *slot = std::max(*slot, zero ? 0 : 1);
  }
  return gzip >= 0 ? gzip == 1 : star == 1;
}

}  // namespace grasp::server::detail
