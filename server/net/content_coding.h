#pragma once
// Content codings of responses (RFC 9110, 8.4 and 12.5.3): the choice from a request's
// Accept-Encoding, and gzip (RFC 1952, through zlib), incremental so that a streamed body can be
// coded piece by piece.
#include <memory>
#include <string>
#include <string_view>
#include <utility>

#include <zlib.h>

#include "server/net/chunk_body.h"

namespace rollout::server::net {

enum class ContentCoding { kIdentity, kGzip };

// gzip when Accept-Encoding gives gzip (or x-gzip, or "*" without an explicit gzip entry) a
// q-value above 0; identity otherwise, including when the header is absent or malformed
// (identity is always acceptable unless refused, and even then a server may send it: 12.5.3).
ContentCoding ChooseContentCoding(std::string_view accept_encoding);

// An incremental gzip coder (RFC 1952 through zlib's deflate): Write appends the compressed
// bytes that are ready (deflate holds back up to its window before emitting a block), Finish the
// last block and the trailer (CRC-32 and length). Memory: zlib's state (~256 KiB at level 1).
class GzipEncoder {
 public:
  // level: zlib's 1 (fastest) .. 9 (smallest). Level 1: on a 10 MB samples CSV, 107 ms of CPU
  // for a ratio of 2.42 against 599 ms for 2.64 at level 6 (BENCHMARKS.md, Interop).
  explicit GzipEncoder(int level = 1);
  ~GzipEncoder();
  GzipEncoder(const GzipEncoder&) = delete;
  GzipEncoder& operator=(const GzipEncoder&) = delete;

  void Write(std::string_view in, std::string& out);
  void Finish(std::string& out);

 private:
  void Deflate(std::string_view in, int flush, std::string& out);
  z_stream z_{};
};

// A streamed body, gzip-coded piece by piece: each Next() codes the inner source's next piece
// (deflate may hold it back, giving an empty piece), and the inner source's end writes the last
// block and the trailer. A failed inner source fails this one (no trailer: the client sees a
// truncated gzip stream, never a complete wrong one).
class GzipSource final : public ChunkSource {
 public:
  explicit GzipSource(std::shared_ptr<ChunkSource> inner, int level = 1)
      : inner_(std::move(inner)), gzip_(level) {}
  std::string content_type() const override { return inner_->content_type(); }
  bool Next(std::string& out) override;
  std::string error() const override { return inner_->error(); }

 private:
  std::shared_ptr<ChunkSource> inner_;
  GzipEncoder gzip_;
  std::string piece_;
  bool finished_ = false;
};

// The whole of `body`, gzip-coded.
std::string Gzip(std::string_view body, int level = 1);

}  // namespace rollout::server::net
