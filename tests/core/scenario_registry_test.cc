// Registry-wide checks: every scenario's schema is sound, every bound is enforced with the
// parameter's name, and every scenario is deterministic bit for bit (STYLE.md 5).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>

#include "recording_sink.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

using namespace rollout;

TEST_CASE("every scenario declares a documented schema with a duration", "[registry]") {
  std::set<std::string> ids;
  for (const auto& s : core::Scenarios()) {
    INFO(s.info.id);
    CHECK(ids.insert(s.info.id).second);  // unique ids
    CHECK(s.info.id.rfind(s.info.system == "arm" ? "arm" : s.info.system, 0) == 0);
    CHECK(!s.info.title.empty());
    CHECK(!s.info.figures.empty());
    CHECK(s.info.FindParam("duration") != nullptr);
    std::set<std::string> names;
    for (const auto& p : s.info.params) {
      INFO(p.name);
      CHECK(names.insert(p.name).second);
      CHECK(!p.description.empty());
      if (p.type != core::ParamType::kChoice) CHECK(!p.unit.empty());
      // The default satisfies its own spec.
      CHECK(p.Check(p.default_value).ok());
    }
  }
}

TEST_CASE("every bound of every parameter is enforced and names the parameter", "[registry]") {
  for (const auto& s : core::Scenarios()) {
    for (const auto& p : s.info.params) {
      INFO(s.info.id << " " << p.name);
      std::vector<core::ParamValue> bad;
      if (p.type == core::ParamType::kNumber || p.type == core::ParamType::kInteger) {
        if (std::isfinite(p.min)) bad.emplace_back(p.min_exclusive ? p.min : p.min - 1.0 - std::abs(p.min));
        if (std::isfinite(p.max)) bad.emplace_back(p.max_exclusive ? p.max : p.max + 1.0 + std::abs(p.max));
        bad.emplace_back(std::nan(""));
        bad.emplace_back(std::string("text"));
      } else if (p.type == core::ParamType::kChoice) {
        bad.emplace_back(std::string("no-such-choice"));
        bad.emplace_back(1.0);
      } else {
        const auto& def = std::get<std::vector<double>>(p.default_value);
        if (p.max_length < (1 << 20)) bad.emplace_back(std::vector<double>(static_cast<size_t>(p.max_length) + 1, def.empty() ? 0.0 : def[0]));
        if (p.min_length > 0) bad.emplace_back(std::vector<double>(static_cast<size_t>(p.min_length) - 1, def.empty() ? 0.0 : def[0]));
        if (!def.empty() && std::isfinite(p.max)) {
          auto v = def;
          v.back() = p.max + 1.0 + std::abs(p.max);
          bad.emplace_back(v);
        }
      }
      for (const auto& value : bad) {
        auto built = core::BuildScenario(s.info.id, {{p.name, value}});
        REQUIRE_FALSE(built.ok());
        CHECK(built.status().code() == core::StatusCode::kInvalidArgument);
        CHECK(built.status().field().rfind(p.name, 0) == 0);
        CHECK(!built.status().message().empty());
      }
    }
    auto unknown = core::BuildScenario(s.info.id, {{"no_such_parameter", 1.0}});
    REQUIRE_FALSE(unknown.ok());
    CHECK(unknown.status().field() == "no_such_parameter");
  }
  auto missing = core::BuildScenario("no.such.scenario", {});
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.status().code() == core::StatusCode::kNotFound);
  CHECK(missing.status().field() == "scenario");
}

TEST_CASE("every scenario is deterministic bit for bit at its defaults", "[registry]") {
  for (const auto& s : core::Scenarios()) {
    INFO(s.info.id);
    auto model = core::BuildScenario(s.info.id, {});
    REQUIRE(model.ok());
    test::RecordingSink a, b;
    const auto sa = core::Simulate(*model, a);
    const auto sb = core::Simulate(*model, b);
    CHECK(sa.reason == core::EndReason::kReachedEnd);
    CHECK(sa.reason == sb.reason);
    REQUIRE(a.rows.size() == b.rows.size());
    REQUIRE(!a.rows.empty());
    bool identical = true;
    for (size_t i = 0; i < a.rows.size() && identical; ++i) {
      identical = a.rows[i].size() == b.rows[i].size() &&
                  std::memcmp(a.rows[i].data(), b.rows[i].data(),
                              sizeof(double) * static_cast<size_t>(a.rows[i].size())) == 0;
    }
    CHECK(identical);
    CHECK(a.events.size() == b.events.size());
    // The layout's first channel is time and the rows are time-ordered.
    CHECK(a.layout.channels.front().name == "t");
    for (size_t i = 1; i < a.rows.size(); ++i) CHECK(a.rows[i][0] > a.rows[i - 1][0]);
  }
}

// Controller::CalcOutputs writes its row by index while channels() names the columns: a law that
// leaves a column unwritten (or whose list grew without its writer) fails here. The row starts
// as a NaN with a payload no computation produces; the row is the one the simulators log at
// t = 0 (fresh memory, the initial state). A write past the row's end is caught by the
// sanitizer builds (the row is exactly channels().size() long).
TEST_CASE("every scenario's controller writes every output channel it declares", "[registry]") {
  const std::uint64_t kSentinelBits = 0x7ff8dead0000beefULL;
  double sentinel = 0.0;
  std::memcpy(&sentinel, &kSentinelBits, sizeof sentinel);
  for (const auto& s : core::Scenarios()) {
    INFO(s.info.id);
    auto model = core::BuildScenario(s.info.id, {});
    REQUIRE(model.ok());
    const core::Controller& controller = model->controller();
    const auto channels = controller.channels();
    REQUIRE(!channels.empty());
    const auto memory = controller.MakeMemory(model->x0);
    const Eigen::VectorXd u = Eigen::VectorXd::Zero(model->plant->num_inputs());
    Eigen::VectorXd out = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(channels.size()),
                                                    sentinel);
    controller.CalcOutputs(0.0, model->x0, u, *memory, out);
    for (std::size_t k = 0; k < channels.size(); ++k) {
      INFO("channel " << k << " " << channels[k].name);
      std::uint64_t bits = 0;
      std::memcpy(&bits, &out[static_cast<Eigen::Index>(k)], sizeof bits);
      CHECK(bits != kSentinelBits);
    }
  }
}
