// A table of bad requests, each with the status it must get and the JSON pointer its problem
// document must name (RFC 9457). Never a 500 for bad input.
#include <catch2/catch.hpp>

#include <thread>

#include "http_client.h"
#include "test_server.h"

using namespace rollout::testing;

namespace {

struct BadRequest {
  std::string name;
  http::verb method;
  std::string target;
  std::string body;
  unsigned status;
  std::string pointer;  // "-" : the problem has no field errors to check
  std::string content_type = "application/json";
};

}  // namespace

TEST_CASE("a table of bad requests gets the right status and pointer", "[http]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.limits.max_body_bytes = 64 * 1024;
  TestServer server(config);
  HttpClient client(server.port());

  // A finished run for the 409 cases: cancelled while queued or running, then it is finished.
  auto submitted = client.Post("/api/runs", R"({"scenario":"ball_plate.position","duration":1})");
  REQUIRE(submitted.status == 202);
  const std::string run = submitted.json().at("id");
  client.Post("/api/runs/" + run + "/cancel", "");
  for (int i = 0; i < 500; ++i) {
    const std::string status = client.Get("/api/runs/" + run).json().at("status");
    if (status != "queued" && status != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  using V = http::verb;
  const std::string huge_label(300, 'x');
  const std::vector<BadRequest> table = {
      {"malformed JSON", V::post, "/api/runs", "{\"scenario\":", 400, ""},
      {"trailing garbage", V::post, "/api/runs", "{\"scenario\":\"a\"} x", 400, ""},
      {"not JSON at all", V::post, "/api/runs", "scenario=ball_plate.position", 400, ""},
      {"empty body", V::post, "/api/runs", "", 400, ""},
      {"body is an array", V::post, "/api/runs", "[1,2]", 422, ""},
      {"body is a number", V::post, "/api/runs", "42", 422, ""},
      {"missing scenario", V::post, "/api/runs", "{}", 422, "/scenario"},
      {"scenario is a number", V::post, "/api/runs", R"({"scenario":7})", 422, "/scenario"},
      {"unknown scenario", V::post, "/api/runs", R"({"scenario":"ball_plate.nope"})", 422,
       "/scenario"},
      {"unknown field", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","colour":"red"})", 422, "/colour"},
      {"params not an object", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","params":[1]})", 422, "/params"},
      {"unknown parameter", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","params":{"nope":1}})", 422, "/params/nope"},
      {"parameter of the wrong type", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","params":{"rho_n":"big"}})", 422, "/params/rho_n"},
      {"parameter out of range", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","params":{"rho_n":-1}})", 422, "/params/rho_n"},
      {"integer parameter not integral", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","params":{"max_cycles":1.5}})", 422,
       "/params/max_cycles"},
      {"bad mode", V::post, "/api/runs", R"({"scenario":"ball_plate.position","mode":"turbo"})",
       422, "/mode"},
      {"speed zero", V::post, "/api/runs", R"({"scenario":"ball_plate.position","speed":0})", 422,
       "/speed"},
      {"speed too high", V::post, "/api/runs", R"({"scenario":"ball_plate.position","speed":1e9})",
       422, "/speed"},
      {"negative seed", V::post, "/api/runs", R"({"scenario":"ball_plate.position","seed":-3})",
       422, "/seed"},
      {"negative duration", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","duration":-5})", 422, "/duration"},
      {"label too long", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","label":")" + huge_label + "\"}", 422, "/label"},
      {"number overflow", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","speed":1e999})", 400, ""},
      {"wrong content type", V::post, "/api/runs", R"({"scenario":"ball_plate.position"})", 415,
       "-", "text/plain"},
      {"huge body", V::post, "/api/runs",
       R"({"scenario":"ball_plate.position","label":")" + std::string(70000, 'y') + "\"}", 413,
       "-"},
      {"bad limit", V::get, "/api/runs?limit=0", "", 422, "/limit"},
      {"limit not a number", V::get, "/api/runs?limit=ten", "", 422, "/limit"},
      {"limit too large", V::get, "/api/runs?limit=100000", "", 422, "/limit"},
      {"bad cursor", V::get, "/api/runs?cursor=not-a-cursor", "", 422, "/cursor"},
      {"bad status filter", V::get, "/api/runs?status=sleeping", "", 422, "/status"},
      {"unknown query parameter", V::get, "/api/runs?colour=red", "", 422, "/colour"},
      {"bad created_from", V::get, "/api/runs?created_from=yesterday", "", 422, "/created_from"},
      {"unknown run", V::get, "/api/runs/r_0000000000000_000000", "", 404, "-"},
      {"run id with a slash", V::get, "/api/runs/..%2f..%2fetc", "", 404, "-"},
      {"run id far too long", V::get, "/api/runs/r_" + std::string(500, '1'), "", 404, "-"},
      {"samples of an unknown run", V::get, "/api/runs/r_0000000000000_000000/samples", "", 404,
       "-"},
      {"samples: bad format", V::get, "/api/runs/" + run + "/samples?format=xml", "", 422,
       "/format"},
      {"samples: every=0", V::get, "/api/runs/" + run + "/samples?every=0", "", 422, "/every"},
      {"samples: from > to", V::get, "/api/runs/" + run + "/samples?from=2&to=1", "", 422, "-"},
      {"samples: unknown channel", V::get, "/api/runs/" + run + "/samples?channels=zz", "", 422,
       "/channels"},
      {"cancel a finished run", V::post, "/api/runs/" + run + "/cancel", "", 409, "-"},
      {"cancel an unknown run", V::post, "/api/runs/r_0000000000000_000000/cancel", "", 404, "-"},
      {"delete an unknown run", V::delete_, "/api/runs/r_0000000000000_000000", "", 404, "-"},
      {"PUT on runs", V::put, "/api/runs", "{}", 405, "-"},
      {"DELETE on scenarios", V::delete_, "/api/scenarios", "", 405, "-"},
      {"POST on a run", V::post, "/api/runs/" + run, "{}", 405, "-"},
      {"unknown endpoint", V::get, "/api/v2/runs", "", 404, "-"},
  };
  REQUIRE(table.size() >= 25);
  for (const auto& c : table) {
    INFO(c.name << ": " << http::to_string(c.method) << " " << c.target.substr(0, 80));
    HttpClient fresh(server.port());  // a 413 closes its connection
    auto r = fresh.Request(c.method, c.target, c.body, {{"Content-Type", c.content_type}});
    CHECK(r.status == c.status);
    CHECK(r.status < 500);
    CHECK(r.header("content-type") == "application/problem+json");
    const auto doc = r.json();
    CHECK(doc.at("status") == r.status);
    CHECK(doc.at("type").get<std::string>().rfind("urn:rollout:problem:", 0) == 0);
    CHECK(!doc.at("title").get<std::string>().empty());
    CHECK(doc.at("errors").is_array());
    if (c.pointer != "-") {
      REQUIRE(!doc.at("errors").empty());
      CHECK(doc.at("errors").at(0).at("pointer") == c.pointer);
      CHECK(!doc.at("errors").at(0).at("message").get<std::string>().empty());
    }
  }
}

TEST_CASE("a full run queue answers 429 with Retry-After and stores nothing", "[http]") {
  TempDir dir;
  auto config = TestConfig(dir);
  config.live_workers = 1;
  config.queue_capacity = 1;
  TestServer server(config);
  HttpClient client(server.port());
  // One live run occupies the live worker; one more waits in the single live queue slot.
  auto running = client.Post(
      "/api/runs", R"({"scenario":"ball_plate.position","mode":"live","speed":1,"duration":60})");
  REQUIRE(running.status == 202);
  const std::string running_id = running.json().at("id");
  for (int i = 0; i < 200; ++i) {
    if (client.Get("/api/runs/" + running_id).json().at("status") == "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::string live_run = R"({"scenario":"ball_plate.position","mode":"live","duration":1})";
  auto queued = client.Post("/api/runs", live_run);
  REQUIRE(queued.status == 202);
  auto refused = client.Post("/api/runs", live_run);
  CHECK(refused.status == 429);
  CHECK(refused.header("retry-after") == "1");
  CHECK(refused.json().at("type") == "urn:rollout:problem:queue-full");
  CHECK(client.Get("/api/runs").json().at("runs").size() == 2);
  CHECK(client.Post("/api/runs/" + running_id + "/cancel", "").status < 300);
}
