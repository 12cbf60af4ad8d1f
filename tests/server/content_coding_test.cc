// Accept-Encoding negotiation (RFC 9110, 12.5.3) and the incremental gzip coder, decoded with
// zlib's inflate and compared with the uncompressed input.
#include <catch2/catch.hpp>

#include <zlib.h>

#include <string>

#include "server/net/content_coding.h"

namespace {

using rollout::server::net::ChooseContentCoding;
using rollout::server::net::ContentCoding;

std::string GunzipBody(const std::string& in) {
  z_stream z{};
  REQUIRE(inflateInit2(&z, 15 + 16) == Z_OK);  // gzip wrapper only
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  std::string out;
  char buf[16384];
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  CHECK(rc == Z_STREAM_END);  // a complete gzip member, trailer (CRC32, length) checked
  CHECK(z.avail_in == 0);     // nothing after it
  inflateEnd(&z);
  return out;
}

}  // namespace

TEST_CASE("Accept-Encoding: gzip only when allowed, q-values respected, identity by default", "[coding]") {
  struct Case {
    const char* header;
    ContentCoding want;
  };
  const Case cases[] = {
      {"", ContentCoding::kIdentity},
      {"identity", ContentCoding::kIdentity},
      {"gzip", ContentCoding::kGzip},
      {"GZIP", ContentCoding::kGzip},
      {"x-gzip", ContentCoding::kGzip},
      {"gzip, deflate, br", ContentCoding::kGzip},
      {"br;q=1.0, gzip;q=0.8, *;q=0.1", ContentCoding::kGzip},
      {"gzip;q=0", ContentCoding::kIdentity},
      {"gzip; q=0.000", ContentCoding::kIdentity},
      {"gzip;q=0.001", ContentCoding::kGzip},
      {"*", ContentCoding::kGzip},
      {"*;q=0", ContentCoding::kIdentity},
      {"*;q=0.5, gzip;q=0", ContentCoding::kIdentity},  // the explicit entry wins over *
      {"gzip;q=0, *", ContentCoding::kIdentity},
      {"deflate, br", ContentCoding::kIdentity},
      {"gzip;q=2", ContentCoding::kIdentity},     // malformed q: the element is ignored
      {"gzip;q=abc", ContentCoding::kIdentity},
      {" ,, gzip ;  q=0.5 ,", ContentCoding::kGzip},
      {"gzipx", ContentCoding::kIdentity},
  };
  for (const auto& c : cases) {
    INFO("Accept-Encoding: '" << c.header << "'");
    CHECK(ChooseContentCoding(c.header) == c.want);
  }
}

TEST_CASE("gzip encoder: written in pieces or whole, it decodes to the input", "[coding]") {
  std::string body;
  for (int i = 0; i < 100000; ++i) body += std::to_string(i) + ",0.125,-3e-7\n";
  const std::string whole = rollout::server::net::Gzip(body);
  CHECK(GunzipBody(whole) == body);
  CHECK(whole.size() < body.size() / 3);  // repetitive CSV compresses well

  rollout::server::net::GzipEncoder gz;
  std::string coded;
  std::size_t outputs = 0;
  for (std::size_t at = 0; at < body.size(); at += 65536) {
    const std::size_t before = coded.size();
    gz.Write(std::string_view(body).substr(at, 65536), coded);
    outputs += coded.size() > before;
  }
  gz.Finish(coded);
  CHECK(GunzipBody(coded) == body);
  CHECK(outputs > 3);  // bytes come out as the input goes in, not only at the end
  CHECK(GunzipBody(rollout::server::net::Gzip("")).empty());
}
