// libFuzzer target: raw bytes as one HTTP/1.1 connection delivers them, through the server's own
// request parser settings (header and body limits of net::HttpLimits, as http_session.cc sets
// them) and, for every complete request, net::HttpApp with the server's real routes
// (handlers::AddRoutes) over a real RunService and SQLite file: target and query parsing,
// headers (Content-Type, Authorization, Origin, Upgrade), every REST handler and the WebSocket
// upgrade decision. The literal "RUNID" in the input is replaced by the id of a finished run, so
// the samples, events, cancel and delete paths are reached.
//
// Determinism: the service's one worker is held by a paused live run whose id the input cannot
// name, so an accepted POST /api/runs is stored as queued (at most queue_capacity = 4, then 503)
// and no simulation runs in the background while fuzzing.
//
// Properties: no response is a 500 (a handler threw or the service reported an internal error);
// every 4xx/5xx body is application/problem+json and parses as JSON; every response serializes
// and parses again as HTTP.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "check.h"
#include "fixture.h"
#include "server/handlers/routes.h"
#include "server/net/http_app.h"

namespace {

namespace net = rollout::server::net;
namespace http = net::http;

struct HttpFixture {
  rollout::fuzz::ServiceFixture service;
  std::string blocker;  // the paused live run holding the worker
  std::filesystem::path web = std::filesystem::temp_directory_path() /
                              ("rollout_fuzz_web_" + std::to_string(std::random_device{}()));
  std::unique_ptr<net::HttpApp> app;

  HttpFixture() {
    std::filesystem::create_directories(web / "sub");
    std::ofstream(web / "index.html") << "<!doctype html><title>rollout</title>";
    std::ofstream(web / "sub" / "a.js") << "export const a = 1;";
    net::HttpLimits limits;
    app = std::make_unique<net::HttpApp>(net::AccessPolicy{}, limits, net::StaticFiles(web));
    rollout::server::handlers::Deps deps;
    deps.service = &service.service();
    deps.openapi_json = R"({"openapi":"3.1.0"})";
    rollout::server::handlers::AddRoutes(*app, deps);
    Block();
  }

  void Block() {
    blocker = service.Submit(
        R"({"scenario":"ball_plate.position","mode":"live","speed":0.001,"duration":100})");
    auto paused = service.service().Pause(blocker);
    if (!paused.ok()) rollout::fuzz::FixtureFailed("pause: " + paused.error().message);
  }

  // An input may delete the finished run: then free the worker (cancel what is queued and the
  // blocker), run a new finished run, and block again.
  const std::string& FinishedRun() {
    auto& svc = service.service();
    if (svc.Get(service.finished_id()).ok()) return service.finished_id();
    rollout::server::RunFilter queued;
    queued.statuses = {rollout::server::RunStatus::kQueued};
    queued.limit = 500;
    if (auto page = svc.List(queued); page.ok()) {
      for (const auto& r : page->runs) (void)svc.Cancel(r.id);
    }
    (void)svc.Cancel(blocker);
    replacement = service.SubmitAndWait(R"({"scenario":"unicycle.straight","duration":2})");
    Block();
    return replacement;
  }
  std::string replacement;
};

HttpFixture& Fixture() {
  static auto* fixture = new HttpFixture();  // lives until exit
  return *fixture;
}

std::string Serialize(http::message_generator gen) {
  std::string out;
  boost::beast::error_code ec;
  while (!gen.is_done()) {
    auto buffers = gen.prepare(ec);
    FUZZ_CHECK(!ec, "serializing a response: " + ec.message());
    std::size_t n = 0;
    for (auto b : buffers) {
      out.append(static_cast<const char*>(b.data()), b.size());
      n += b.size();
    }
    gen.consume(n);
  }
  return out;
}

void CheckResponse(const std::string& wire, bool head) {
  http::response_parser<http::string_body> parser;
  parser.body_limit(1ull << 30);
  parser.skip(head);  // a HEAD response has a Content-Length but no body
  // Header and body in one put(): a non-eager parser stops after the header, and the put_eof
  // below would then call a whole response "partial".
  parser.eager(true);
  boost::beast::error_code ec;
  parser.put(boost::asio::buffer(wire), ec);
  if (!ec && !parser.is_done()) parser.put_eof(ec);
  FUZZ_CHECK(!ec && parser.is_done(), "the response does not parse as HTTP: " + ec.message());
  const auto& res = parser.get();
  const unsigned status = res.result_int();
  FUZZ_CHECK(status != 500, "500: " + res.body());
  if (status >= 400 && !head) {
    FUZZ_CHECK(res[http::field::content_type] == "application/problem+json",
               "an error response that is not problem+json (" + std::to_string(status) + ")");
    FUZZ_CHECK(rollout::api::Json::accept(res.body()), "a problem body that is not JSON");
  }
}

std::string WithRunId(std::string text, const std::string& id) {
  for (std::size_t at = text.find("RUNID"); at != std::string::npos; at = text.find("RUNID", at)) {
    text.replace(at, 5, id);
    at += id.size();
  }
  return text;
}

}  // namespace

// The fixture (a finished run, for the ws target a live one) is made before the first input, so
// its set-up time does not count against libFuzzer's per-input timeout.
extern "C" int LLVMFuzzerInitialize(int* /*argc*/, char*** /*argv*/) {
  (void)Fixture();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto& fx = Fixture();
  const std::string input =
      WithRunId(std::string(reinterpret_cast<const char*>(data), size), fx.FinishedRun());
  boost::asio::const_buffer rest(input.data(), input.size());
  // Pipelined requests on one connection, as http_session.cc reads them (a bounded number).
  for (int request_no = 0; request_no < 4 && rest.size() > 0; ++request_no) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(fx.app->limits().max_body_bytes);
    parser.header_limit(fx.app->limits().max_header_bytes);
    boost::beast::error_code ec;
    std::size_t used = 0;
    while (rest.size() > 0 && !parser.is_done()) {
      const std::size_t n = parser.put(rest, ec);
      if (ec == http::error::need_more) {
        ec = {};
        if (n == 0) break;
      }
      if (ec) break;
      rest += n;
      used += n;
      if (n == 0) break;
    }
    if (!parser.is_done() && !ec) parser.put_eof(ec);
    if (ec || !parser.is_done()) return 0;  // the session answers 400/413/431 and closes
    (void)used;
    net::Request request = parser.release();
    const bool head = request.method() == http::verb::head;
    if (net::websocket::is_upgrade(request)) {
      net::WsDecision decision = fx.app->HandleUpgrade(request);
      if (decision.refusal) {
        CheckResponse(Serialize(http::message_generator(std::move(*decision.refusal))), head);
      }
      continue;
    }
    CheckResponse(Serialize(fx.app->Handle(request)), head);
  }
  return 0;
}
