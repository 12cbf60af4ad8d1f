#pragma once
// Streamed responses: a body produced piece by piece while it is written, so a response of any
// size costs a bounded amount of memory (one piece, plus whatever the producer keeps).
//
// A handler returns StreamResponse(request, status, source). The session's async_write pulls
// the body through ChunkBody's writer: every time the previous piece has been written to the
// socket, the writer asks the source for the next one. Each pull runs on the connection's I/O
// thread and should do a bounded amount of work (about kChunkBytes of output): between two
// pulls the thread serves other connections, which is what keeps one large download from
// delaying other requests.
//
// Framing (RFC 9112, 6 and 7.1): HTTP/1.1 responses use chunked transfer coding; an HTTP/1.0
// client gets a close-delimited body (the connection closes after it). A source that fails
// midway (its data disappeared, a store error) makes the write fail: the connection is closed
// without the final zero-length chunk, so the client sees a truncated response, never a
// well-formed wrong one. A HEAD request gets the headers only (no Content-Length: the length is
// known only by producing the body, RFC 9110, 9.3.2).
#include <cstddef>
#include <memory>
#include <string>

#include <boost/optional.hpp>

#include "server/net/beast.h"

namespace rollout::server::net {

// A producer of one response body. Used by one connection at a time; not thread-safe.
class ChunkSource {
 public:
  virtual ~ChunkSource() = default;
  // The media type of the whole body ("application/json", "text/csv; charset=utf-8", ...).
  virtual std::string content_type() const = 0;
  // Replaces `out` with the next piece of the body and returns true (a piece may be empty), or
  // returns false when there is nothing more: the body is complete if error() is empty, else
  // it was cut short for that reason.
  virtual bool Next(std::string& out) = 0;
  virtual std::string error() const { return {}; }
};

// Size a source should aim at for one piece: large enough that per-piece overhead (a syscall,
// a chunk header) is negligible, small enough to interleave other connections finely.
inline constexpr std::size_t kChunkBytes = 64 * 1024;

// A Beast body whose value is a ChunkSource (null: an empty body). It has no size(), so
// prepare_payload() chooses chunked coding for HTTP/1.1.
struct ChunkBody {
  using value_type = std::shared_ptr<ChunkSource>;

  class writer {
   public:
    using const_buffers_type = asio::const_buffer;

    template <bool isRequest, class Fields>
    writer(const http::header<isRequest, Fields>& /*header*/, const value_type& body)
        : source_(body) {}

    void init(beast::error_code& ec) { ec = {}; }

    boost::optional<std::pair<const_buffers_type, bool>> get(beast::error_code& ec);

   private:
    value_type source_;
    std::string piece_;
  };
};

// The error a failed source reports to the write (the session then closes the connection).
const beast::error_code& ChunkSourceFailed();

using ChunkResponse = http::response<ChunkBody>;

// A streamed response: Content-Type from the source, Cache-Control: no-store like the other
// API responses, keep-alive as the request asks (HTTP/1.1) or closed (HTTP/1.0). For HEAD the
// source is not used. Add further headers on the result before returning it.
ChunkResponse StreamResponse(const Request& request, http::status status,
                             std::shared_ptr<ChunkSource> source);

}  // namespace rollout::server::net
