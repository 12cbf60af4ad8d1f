#pragma once
// Short names for the Boost.Beast / Asio types the HTTP layer uses everywhere.
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace rollout::server::net {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

// Requests are read whole into a string (bounded by HttpLimits::max_body_bytes).
using Request = http::request<http::string_body>;
using StringResponse = http::response<http::string_body>;

}  // namespace rollout::server::net
