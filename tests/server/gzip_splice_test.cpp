// gzip_splice.h (private to grasp::server): a body deflated once plus a per-request tail must be
// one valid gzip member that any inflater decodes to the concatenation; Accept-Encoding parsing.

#include "gzip_splice.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <random>
#include <string>

namespace grasp::server::detail {
namespace {

// Inflates a gzip member with zlib (window bits 16 + 15: gzip only); sets ok false when the
// stream is not one complete valid member (bad header, CRC, length or trailing bytes).
std::string gunzip(const std::string& in, bool& ok) {
  z_stream z{};
  ok = inflateInit2(&z, 16 + 15) == Z_OK;
  if (!ok) return {};
  std::string out;
  char buf[16384];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  ok = rc == Z_STREAM_END && z.avail_in == 0;
  inflateEnd(&z);
  return out;
}

std::string json_like(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s = "{\"curve\":[";
  while (s.size() < n) {
    s += "{\"approach_deg\":" + std::to_string(rng() % 360) + ",\"q\":0." + std::to_string(rng()) +
         "},";
  }
  return s;
}

TEST(GzipSplice, PrefixDeflatedOncePlusAnyTailInflatesToTheConcatenation) {
  for (const std::size_t size : {std::size_t{0}, std::size_t{1}, std::size_t{47000}}) {
    const std::string prefix = json_like(size, 3).substr(0, size);
    const DeflatedPrefix d = deflate_prefix(prefix);
    EXPECT_EQ(d.length, prefix.size());
    if (size > 1000) {
      EXPECT_LT(d.deflated.size(), prefix.size() / 2);  // it compresses
    }
    for (const std::string& tail :
         {std::string(), std::string("}"),
          std::string(",\"timing_ms\":{\"total\":0.41,\"sweep\":0.0},\"cache\":\"hit\"}"),
          std::string(70000, 'x')}) {  // over one stored block (65535 bytes)
      bool ok = false;
      const std::string z = gzip_with_suffix(d, tail);
      EXPECT_EQ(gunzip(z, ok), prefix + tail) << size << " + " << tail.size();
      EXPECT_TRUE(ok) << size << " + " << tail.size();
    }
  }
}

TEST(GzipSplice, ACorruptedMemberIsRejectedByTheInflater) {
  const DeflatedPrefix d = deflate_prefix(json_like(5000, 5));
  std::string z = gzip_with_suffix(d, "}");
  z[z.size() - 6] ^= 0x01;  // a CRC byte
  bool ok = true;
  gunzip(z, ok);
  EXPECT_FALSE(ok);  // the trailer is checked, so the good case above means a right CRC
}

TEST(GzipSplice, AcceptEncodingParsing) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("deflate, gzip, br"));
  EXPECT_TRUE(accepts_gzip("GZip;q=0.5"));
  EXPECT_TRUE(accepts_gzip("x-gzip"));
  EXPECT_TRUE(accepts_gzip("*"));
  EXPECT_TRUE(accepts_gzip(" br ; q=1 , gzip ; q=0.001"));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("br"));
  EXPECT_FALSE(accepts_gzip("identity"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0.000"));
  EXPECT_FALSE(accepts_gzip("*, gzip;q=0"));  // the explicit coding wins over *
  EXPECT_FALSE(accepts_gzip("*;q=0"));
  EXPECT_FALSE(accepts_gzip("gzipx, xgzip"));
}

}  // namespace
}  // namespace grasp::server::detail
