#pragma once
/// SHA-256 for contour_hash, computed by OpenSSL's EVP interface (libcrypto, which cpp-httplib
/// already links). Not for secrets: the hash names cache entries.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX, kept out of this header

namespace grasp::api {

using Sha256Digest = std::array<std::uint8_t, 32>;

/// Incremental hasher: update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// Returns the digest; the hasher must not be updated afterwards.
  Sha256Digest digest();

 private:
  struct Free {
    void operator()(evp_md_ctx_st* ctx) const;
  };
  std::unique_ptr<evp_md_ctx_st, Free> ctx_;
};

Sha256Digest sha256(std::string_view bytes);
/// Lower-case hex of a digest: 64 characters.
std::string to_hex(const Sha256Digest& digest);
/// Lower-case hex of sha256(bytes): 64 characters.
std::string sha256_hex(std::string_view bytes);

}  // namespace grasp::api
