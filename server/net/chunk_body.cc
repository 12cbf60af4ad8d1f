#include "server/net/chunk_body.h"

#include <boost/system/errc.hpp>
#include <spdlog/spdlog.h>

namespace rollout::server::net {

const beast::error_code& ChunkSourceFailed() {
  static const beast::error_code ec =
      boost::system::errc::make_error_code(boost::system::errc::io_error);
  return ec;
}

boost::optional<std::pair<ChunkBody::writer::const_buffers_type, bool>> ChunkBody::writer::get(
    beast::error_code& ec) {
  ec = {};
  if (!source_) return boost::none;
  // An empty piece is skipped: in chunked coding a zero-length chunk would end the body.
  for (;;) {
    piece_.clear();
    if (!source_->Next(piece_)) {
      if (const std::string why = source_->error(); !why.empty()) {
        spdlog::warn("streamed response cut short: {}", why);
        ec = ChunkSourceFailed();
      }
      source_.reset();
      return boost::none;
    }
    if (!piece_.empty()) break;
  }
  // "More" is always claimed: the end is known only when the source says so at the next get().
  return std::make_pair(asio::const_buffer(piece_.data(), piece_.size()), true);
}

ChunkResponse StreamResponse(const Request& request, http::status status,
                             std::shared_ptr<ChunkSource> source) {
  ChunkResponse res{status, request.version()};
  if (source) res.set(http::field::content_type, source->content_type());
  res.set(http::field::cache_control, "no-store");
  // HTTP/1.0 has no chunked coding: the end of the body is the end of the connection.
  res.keep_alive(request.version() >= 11 && request.keep_alive());
  if (request.method() == http::verb::head) return res;  // headers only (see the header)
  res.body() = std::move(source);
  res.prepare_payload();
  return res;
}

}  // namespace rollout::server::net
