// api::ParseRunRequest: every field's type and range, with the JSON pointer of each offence.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "rollout/api/run_request.h"
#include "rollout/core/scenario.h"

namespace {

using rollout::api::Json;
using rollout::api::FieldError;
using rollout::api::ParseRunRequest;

// The first registered scenario that has the parameter (the registry grows while we write this;
// a test that needs a parameter finds a scenario that has one).
const rollout::core::Scenario* ScenarioWith(const std::string& param) {
  for (const auto& s : rollout::core::Scenarios()) {
    if (s.info.FindParam(param) != nullptr) return &s;
  }
  return nullptr;
}

std::vector<std::string> Pointers(const std::vector<FieldError>& errors) {
  std::vector<std::string> out;
  for (const auto& e : errors) out.push_back(e.pointer);
  return out;
}

}  // namespace

TEST_CASE("a minimal request takes the defaults", "[api][run_request]") {
  REQUIRE(!rollout::core::Scenarios().empty());
  const std::string id = rollout::core::Scenarios().front().info.id;
  std::vector<FieldError> errors;
  auto req = ParseRunRequest(Json{{"scenario", id}}, errors);
  REQUIRE(req);
  CHECK(errors.empty());
  CHECK(req->scenario == id);
  CHECK(req->params.empty());
  CHECK(req->mode == rollout::api::RunMode::kBatch);
  CHECK(req->speed == 1.0);
  CHECK(!req->seed);
  CHECK(req->label.empty());
}

TEST_CASE("every field of a full live request is read", "[api][run_request]") {
  const auto* s = ScenarioWith("duration");
  REQUIRE(s != nullptr);
  const auto* dspec = s->info.FindParam("duration");
  // Half-way into the duration's range stays valid whatever its bounds are.
  const double duration = std::isfinite(dspec->max) ? 0.5 * dspec->max : 2.0;
  Json body = {{"scenario", s->info.id}, {"mode", "live"},       {"speed", 2.5},
               {"label", "demo run"},    {"duration", duration}, {"seed", 7}};
  std::vector<FieldError> errors;
  auto req = ParseRunRequest(body, errors);
  REQUIRE(req);
  CHECK(req->mode == rollout::api::RunMode::kLive);
  CHECK(req->speed == 2.5);
  CHECK(req->label == "demo run");
  REQUIRE(req->duration);
  CHECK(*req->duration == duration);
  CHECK(std::get<double>(req->params.at("duration")) == duration);
  REQUIRE(req->seed);
  CHECK(*req->seed == 7);
  if (s->info.FindParam("seed") != nullptr) CHECK(std::get<double>(req->params.at("seed")) == 7.0);
}

TEST_CASE("each bad field is reported at its pointer", "[api][run_request]") {
  const auto* s = ScenarioWith("duration");
  REQUIRE(s != nullptr);
  const std::string id = s->info.id;
  struct Case {
    Json body;
    std::string pointer;
  };
  const std::vector<Case> cases = {
      {Json::array(), ""},
      {Json("text"), ""},
      {Json::object(), "/scenario"},
      {Json{{"scenario", 3}}, "/scenario"},
      {Json{{"scenario", "no.such_scenario"}}, "/scenario"},
      {Json{{"scenario", id}, {"mode", "fast"}}, "/mode"},
      {Json{{"scenario", id}, {"mode", 1}}, "/mode"},
      {Json{{"scenario", id}, {"speed", 0}}, "/speed"},
      {Json{{"scenario", id}, {"speed", -1}}, "/speed"},
      {Json{{"scenario", id}, {"speed", 1001}}, "/speed"},
      {Json{{"scenario", id}, {"speed", "2"}}, "/speed"},
      {Json{{"scenario", id}, {"seed", -1}}, "/seed"},
      {Json{{"scenario", id}, {"seed", 1.5}}, "/seed"},
      {Json{{"scenario", id}, {"seed", "1"}}, "/seed"},
      {Json{{"scenario", id}, {"label", 5}}, "/label"},
      {Json{{"scenario", id}, {"label", std::string(201, 'x')}}, "/label"},
      {Json{{"scenario", id}, {"duration", -1.0}}, "/duration"},
      {Json{{"scenario", id}, {"duration", "long"}}, "/duration"},
      {Json{{"scenario", id}, {"params", Json::array()}}, "/params"},
      {Json{{"scenario", id}, {"params", {{"no_such_param", 1}}}}, "/params/no_such_param"},
      {Json{{"scenario", id}, {"params", {{"duration", "x"}}}}, "/params/duration"},
      {Json{{"scenario", id}, {"params", {{"duration", 1.0}}}, {"duration", 1.0}}, "/duration"},
      {Json{{"scenario", id}, {"colour", "red"}}, "/colour"},
      {Json{{"scenario", id}, {"a/b", 1}}, "/a~1b"},
  };
  for (const auto& c : cases) {
    INFO(c.body.dump());
    std::vector<FieldError> errors;
    CHECK(!ParseRunRequest(c.body, errors));
    REQUIRE(!errors.empty());
    CHECK(Pointers(errors) == std::vector<std::string>{c.pointer});
  }
}

TEST_CASE("all offending fields are reported at once", "[api][run_request]") {
  const std::string id = rollout::core::Scenarios().front().info.id;
  std::vector<FieldError> errors;
  CHECK(!ParseRunRequest(Json{{"scenario", id}, {"speed", -1}, {"mode", "x"}, {"label", 1}},
                         errors));
  auto p = Pointers(errors);
  std::sort(p.begin(), p.end());
  CHECK(p == std::vector<std::string>{"/label", "/mode", "/speed"});
}

TEST_CASE("a parameter out of its range names the parameter", "[api][run_request]") {
  // Find a bounded number parameter and step just outside its upper bound.
  for (const auto& s : rollout::core::Scenarios()) {
    for (const auto& p : s.info.params) {
      if (p.type != rollout::core::ParamType::kNumber || !std::isfinite(p.max)) continue;
      std::vector<FieldError> errors;
      const double outside = p.max + std::max(1.0, std::abs(p.max));
      CHECK(!ParseRunRequest(Json{{"scenario", s.info.id}, {"params", {{p.name, outside}}}},
                             errors));
      REQUIRE(errors.size() == 1);
      CHECK(errors[0].pointer == "/params/" + p.name);
      CHECK(!errors[0].message.empty());
      return;
    }
  }
  FAIL("no bounded number parameter registered");
}
