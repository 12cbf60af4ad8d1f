// rollout: run the built-in scenarios from the command line (API.md, Processes).
//   rollout list
//   rollout run SCENARIO [--set NAME=VALUE]... [--csv FILE] [--json]
#include <CLI/CLI.hpp>

#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "rollout/api/codec.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"

namespace {

using rollout::core::ParamValue;

// Streams samples to a CSV file as they come (header: channel names, first column t).
class CsvSink : public rollout::core::Sink {
 public:
  explicit CsvSink(std::ostream* out) : out_(out) {}
  void OnStart(const rollout::core::RunLayout& layout) override {
    if (out_) rollout::api::WriteCsvHeader(*out_, layout.channels);
  }
  void OnSample(const Eigen::Ref<const Eigen::VectorXd>& row) override {
    if (out_) rollout::api::WriteCsvRow(*out_, row.data(), static_cast<size_t>(row.size()));
    ++rows;
  }
  void OnEvent(const rollout::core::Event& e) override { events.push_back(e); }
  void OnFinish(const rollout::core::SimStatus& s, const rollout::core::Summary& sum) override {
    status = s;
    summary = sum;
  }
  long rows = 0;
  std::vector<rollout::core::Event> events;
  rollout::core::SimStatus status;
  rollout::core::Summary summary;

 private:
  std::ostream* out_;
};

int List() {
  for (const auto& s : rollout::core::Scenarios()) {
    std::cout << s.info.id << "\t" << s.info.title;
    if (!s.info.figures.empty()) std::cout << " (" << s.info.figures << ")";
    std::cout << "\n";
  }
  return 0;
}

int Fail(const std::string& message) {
  std::cerr << "rollout: " << message << "\n";
  return 2;
}

int Run(const std::string& id, const std::vector<std::string>& sets, const std::string& csv,
        bool json) {
  const rollout::core::Scenario* scenario = rollout::core::FindScenario(id);
  if (scenario == nullptr) {
    return Fail("unknown scenario '" + id + "' (see `rollout list`)");
  }
  std::map<std::string, ParamValue> overrides;
  for (const auto& kv : sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) return Fail("--set expects NAME=VALUE, got '" + kv + "'");
    const std::string name = kv.substr(0, eq);
    const rollout::core::ParamSpec* spec = scenario->info.FindParam(name);
    if (spec == nullptr) {
      std::string known;
      for (const auto& p : scenario->info.params) known += (known.empty() ? "" : ", ") + p.name;
      return Fail("parameter '" + name + "': unknown for " + id + " (known: " + known + ")");
    }
    auto value = rollout::api::ParamFromText(*spec, kv.substr(eq + 1));
    if (!value.ok()) return Fail("parameter '" + name + "': " + value.status().message());
    overrides[name] = *value;
  }
  rollout::core::ParamSet resolved;
  auto model = rollout::core::BuildScenario(id, overrides, &resolved);
  if (!model.ok()) {
    const auto& st = model.status();
    const rollout::core::ParamSpec* spec =
        scenario->info.FindParam(st.field().substr(0, st.field().find('/')));
    std::string msg = "parameter '" + st.field() + "': " + st.message();
    if (spec != nullptr && st.message().find(spec->BoundsText()) == std::string::npos &&
        spec->type != rollout::core::ParamType::kChoice) {
      msg += " (bounds " + spec->BoundsText() + ")";
    }
    return Fail(msg);
  }
  std::ofstream file;
  if (!csv.empty()) {
    file.open(csv);
    if (!file) return Fail("cannot write '" + csv + "'");
    file.precision(17);
  }
  CsvSink sink(csv.empty() ? nullptr : &file);
  rollout::core::CancelToken token;
  const auto status = rollout::core::Simulate(*model, sink, &token);
  if (json) {
    rollout::api::Json events = rollout::api::Json::array();
    for (const auto& e : sink.events) events.push_back(rollout::api::ToJson(e));
    rollout::api::Json out = {{"scenario", id},
                              {"params", rollout::api::ToJson(resolved)},
                              {"seed", model->seed},
                              {"status", rollout::api::ToJson(status)},
                              {"summary", rollout::api::ToJson(sink.summary)},
                              {"samples", sink.rows},
                              {"events", events}};
    std::cout << out.dump() << "\n";
  } else {
    std::cerr << id << ": " << rollout::core::ToString(status.reason) << " at t = " << status.t
              << " s (" << status.message << "), " << sink.rows << " samples\n";
    for (const auto& [k, v] : sink.summary) std::cout << k << " = " << v << "\n";
  }
  return status.ok() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rollout: simulations of ball-plate manipulation and TBG trajectory generation"};
  app.require_subcommand(1);
  auto* list = app.add_subcommand("list", "list the scenarios with their titles");
  auto* run = app.add_subcommand("run", "run one scenario");
  std::string id, csv;
  std::vector<std::string> sets;
  bool json = false;
  run->add_option("scenario", id, "scenario id (see `rollout list`)")->required();
  run->add_option("--set", sets, "override a parameter: NAME=VALUE (repeatable)");
  run->add_option("--csv", csv, "write every sample to this CSV file");
  run->add_flag("--json", json, "print the run's summary as one JSON object on stdout");
  CLI11_PARSE(app, argc, argv);
  if (*list) return List();
  return Run(id, sets, csv, json);
}
