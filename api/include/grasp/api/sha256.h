#pragma once
/// SHA-256 (FIPS 180-4), written here for contour_hash. Not constant-time; not for secrets.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace grasp::api {

using Sha256Digest = std::array<std::uint8_t, 32>;

/// Incremental hasher: update() any number of times, then digest() once.
class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  /// Pads and returns the digest; the hasher must not be updated afterwards.
  Sha256Digest digest();

 private:
  void compress(const std::uint8_t* block);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_bytes_ = 0;
};

Sha256Digest sha256(std::string_view bytes);
/// Lower-case hex of a digest: 64 characters.
std::string to_hex(const Sha256Digest& digest);
/// Lower-case hex of sha256(bytes): 64 characters.
std::string sha256_hex(std::string_view bytes);

}  // namespace grasp::api
