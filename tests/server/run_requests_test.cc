// The run endpoints' request parsers (handlers/run_requests.h): typed values, and a JSON
// pointer naming each bad query parameter or command field.
#include <catch2/catch.hpp>

#include "server/handlers/run_requests.h"

namespace {

using namespace rollout::server;
using namespace rollout::server::handlers;

}  // namespace

TEST_CASE("run requests: the runs query names the offending parameter", "[handlers]") {
  auto bad = ParseRunFilter({{"cursor", "garbage"}});
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.error().kind == ServiceError::Kind::kInvalid);
  CHECK(bad.error().errors.at(0).pointer == "/cursor");
  CHECK(ParseRunFilter({{"limit", "0"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"limit", "501"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"limit", "5x"}}).error().errors.at(0).pointer == "/limit");
  CHECK(ParseRunFilter({{"status", "done"}}).error().errors.at(0).pointer == "/status");
  CHECK(ParseRunFilter({{"created_from", "yesterday"}}).error().errors.at(0).pointer ==
        "/created_from");
  CHECK(ParseRunFilter({{"summary_key", "a'b"}}).error().errors.at(0).pointer == "/summary_key");
  CHECK(ParseRunFilter({{"bogus", "1"}}).error().errors.at(0).pointer == "/bogus");
  auto good = ParseRunFilter({{"scenario", "b.two"}, {"status", "failed,cancelled"},
                              {"limit", "7"}, {"created_from", "1970-01-01T00:00:01.100Z"},
                              {"cursor", EncodeCursor(30)}});
  REQUIRE(good.ok());
  CHECK(good->limit == 7);
  CHECK(good->statuses.size() == 2);
  CHECK(good->created_from_ms == std::optional<std::int64_t>(1100));
  CHECK(good->before_seq == std::optional<std::int64_t>(30));
  CHECK_FALSE(DecodeCursor("c1.-5"));
  CHECK_FALSE(DecodeCursor("c1.99999999999999999999"));
}

TEST_CASE("run requests: a store's refused RunFilter member becomes its query parameter",
          "[handlers]") {
  const ServiceError limit =
      ForRunsQuery(ServiceError::InvalidArgument("limit", "must be in 1..500"));
  REQUIRE(limit.errors.size() == 1);
  CHECK(limit.errors[0].pointer == "/limit");
  CHECK(limit.errors[0].message == "must be in 1..500");
  const ServiceError other = ForRunsQuery(ServiceError::NotFound("no run"));
  CHECK(other.errors.empty());
}

TEST_CASE("run requests: WebSocket commands parse into typed live commands", "[handlers]") {
  auto pace = ParseLiveCommand(R"({"type":"pace","speed":2.5})");
  REQUIRE(pace.ok());
  REQUIRE(std::holds_alternative<PaceCommand>(*pace));
  CHECK(std::get<PaceCommand>(*pace).speed == 2.5);
  CHECK(std::get<PauseCommand>(*ParseLiveCommand(R"({"type":"pause"})")).paused);
  CHECK_FALSE(std::get<PauseCommand>(*ParseLiveCommand(R"({"type":"resume"})")).paused);
  CHECK(std::holds_alternative<CancelCommand>(*ParseLiveCommand(R"({"type":"cancel"})")));
  auto disturb = ParseLiveCommand(R"({"type":"disturb","set":{"x":8,"y":-1}})");
  REQUIRE(disturb.ok());
  CHECK(std::get<DisturbCommand>(*disturb).set ==
        std::map<std::string, double>{{"x", 8}, {"y", -1}});

  CHECK(ParseLiveCommand("{not json").error().kind == ServiceError::Kind::kInvalid);
  CHECK(ParseLiveCommand("[1]").error().errors.at(0).pointer == "");
  CHECK(ParseLiveCommand(R"({"type":"jump"})").error().errors.at(0).pointer == "/type");
  CHECK(ParseLiveCommand(R"({"type":"pace"})").error().errors.at(0).pointer == "/speed");
  CHECK(ParseLiveCommand(R"({"type":"disturb","set":{"a/b":"x"}})").error().errors.at(0)
            .pointer == "/set/a~1b");
  CHECK(ParseLiveCommand(std::string(64 * 1024 + 1, ' ')).error().kind ==
        ServiceError::Kind::kInvalid);
}
