#include "server/net/content_coding.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <stdexcept>
#include <string>

#include "server/net/ascii.h"

namespace rollout::server::net {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// The weight of one element's parameters ";q=0.5" (RFC 9110, 12.4.2: qvalue = 0[.ddd] /
// 1[.000]); 1 without a q parameter; -1 if q is malformed (the element is then ignored).
double Weight(std::string_view params) {
  double q = 1.0;
  while (!params.empty()) {
    const auto semi = params.find(';');
    const std::string_view p = Trim(params.substr(0, semi));
    params = semi == std::string_view::npos ? std::string_view{} : params.substr(semi + 1);
    const auto eq = p.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view name = Trim(p.substr(0, eq));
    if (name != "q" && name != "Q") continue;
    const std::string_view value = Trim(p.substr(eq + 1));
    double v = 0;
    const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
    if (r.ec != std::errc() || r.ptr != value.data() + value.size() || v < 0 || v > 1) return -1;
    q = v;
  }
  return q;
}

}  // namespace

ContentCoding ChooseContentCoding(std::string_view header) {
  double gzip = -1, star = -1;  // -1: not mentioned
  while (!header.empty()) {
    const auto comma = header.find(',');
    const std::string_view element = Trim(header.substr(0, comma));
    header = comma == std::string_view::npos ? std::string_view{} : header.substr(comma + 1);
    const auto semi = element.find(';');
    const std::string_view coding = Trim(element.substr(0, semi));
    const double q = Weight(semi == std::string_view::npos ? std::string_view{} : element.substr(semi + 1));
    if (q < 0) continue;
    if (EqualsIgnoreCase(coding, "gzip") || EqualsIgnoreCase(coding, "x-gzip")) {
      gzip = std::max(gzip, q);
    } else if (coding == "*") {
      star = std::max(star, q);
    }
  }
  // An explicit gzip entry wins over "*" (12.5.3: "*" matches any coding not listed).
  const double w = gzip >= 0 ? gzip : star;
  return w > 0 ? ContentCoding::kGzip : ContentCoding::kIdentity;
}

GzipEncoder::GzipEncoder(int level) {
  // windowBits 15 + 16: a gzip header and trailer (RFC 1952) instead of zlib's (RFC 1950);
  // memLevel 8 is zlib's default. Fails only on bad arguments or no memory: a broken invariant.
  const int rc = deflateInit2(&z_, level, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  if (rc != Z_OK) throw std::runtime_error("zlib deflateInit2 failed: " + std::to_string(rc));
}

GzipEncoder::~GzipEncoder() { deflateEnd(&z_); }

void GzipEncoder::Deflate(std::string_view in, int flush, std::string& out) {
  // zlib's API takes a non-const input pointer but does not write through it.
  z_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z_.avail_in = static_cast<uInt>(in.size());
  char buf[32 * 1024];
  for (;;) {
    z_.next_out = reinterpret_cast<Bytef*>(buf);
    z_.avail_out = sizeof buf;
    const int rc = deflate(&z_, flush);
    if (rc == Z_STREAM_ERROR) throw std::runtime_error("zlib deflate: inconsistent stream state");
    out.append(buf, sizeof buf - z_.avail_out);
    if (flush == Z_FINISH ? rc == Z_STREAM_END : (z_.avail_in == 0 && z_.avail_out != 0)) return;
  }
}

void GzipEncoder::Write(std::string_view in, std::string& out) {
  // uInt lengths: feed very large inputs in pieces.
  while (!in.empty()) {
    const std::size_t n = std::min<std::size_t>(in.size(), 1u << 30);
    Deflate(in.substr(0, n), Z_NO_FLUSH, out);
    in.remove_prefix(n);
  }
}

void GzipEncoder::Finish(std::string& out) { Deflate({}, Z_FINISH, out); }

bool GzipSource::Next(std::string& out) {
  out.clear();
  if (finished_) return false;
  if (inner_->Next(piece_)) {
    gzip_.Write(piece_, out);
    return true;
  }
  finished_ = true;
  if (!inner_->error().empty()) return false;
  gzip_.Finish(out);
  return true;
}

std::string Gzip(std::string_view body, int level) {
  GzipEncoder gz(level);
  std::string out;
  out.reserve(body.size() / 2 + 64);
  gz.Write(body, out);
  gz.Finish(out);
  return out;
}

}  // namespace rollout::server::net
